// UseOneMallocArena: where glibc is the allocator, the limit is set. (What it
// buys is measured, not asserted: docs/performance.md, "Against a tuned
// FAISS".)
#include "index/search/search_allocator.h"

#include <cstdlib>  // __GLIBC__

#include "gtest/gtest.h"

namespace radish::index {
namespace {

TEST(SearchAllocator, OneArenaIsSetUnderGlibc) {
#if defined(__GLIBC__)
  EXPECT_TRUE(UseOneMallocArena());
  EXPECT_TRUE(UseOneMallocArena()) << "setting it again is harmless";
#else
  EXPECT_FALSE(UseOneMallocArena());
#endif
}

}  // namespace
}  // namespace radish::index
