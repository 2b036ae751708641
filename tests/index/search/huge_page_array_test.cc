// MakeHugePageArray: large arrays are aligned to a huge page, usable end to
// end, and (where the kernel has transparent huge pages) carry the advice;
// small ones are plain. Whether the kernel then backs them with huge pages
// depends on its free memory, so it is measured (docs/performance.md), not
// asserted.
#include "index/search/huge_page_array.h"

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace radish::index {
namespace {

bool Aligned(const void* p) {
  return reinterpret_cast<uintptr_t>(p) % kHugePageBytes == 0;
}

// The VmFlags of the mapping holding `p` in /proc/self/smaps ("" if none).
std::string VmFlagsOf(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const uintptr_t a = reinterpret_cast<uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> begin >> dash >> end && dash == '-') {
      inside = begin <= a && a < end;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

bool KernelHasTransparentHugePages() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(f, mode);
  return f.good() && mode.find("[never]") == std::string::npos;
}

TEST(HugePageArray, LargeArraysAreAlignedAndHoldWhatIsWritten) {
  // 5.1 MB: the size of one chunk of default rows, not a multiple of 2 MiB.
  const size_t n = 1024 * 1246;
  std::shared_ptr<float[]> a = MakeHugePageArray<float>(n);
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(Aligned(a.get()));
  for (size_t i = 0; i < n; ++i) a[i] = static_cast<float>(i % 4099);
  for (size_t i = 0; i < n; i += 997) {
    ASSERT_EQ(a[i], static_cast<float>(i % 4099)) << i;
  }
  EXPECT_EQ(a[n - 1], static_cast<float>((n - 1) % 4099));
}

TEST(HugePageArray, WholeHugePagesCarryTheAdvice) {
  if (!KernelHasTransparentHugePages()) {
    GTEST_SKIP() << "this kernel has no transparent huge pages (or they are "
                    "set to never): the advice is refused, harmlessly";
  }
  std::shared_ptr<uint8_t[]> a = MakeHugePageArray<uint8_t>(3 * kHugePageBytes);
  a[0] = 1;  // mapped either way; the flags are there before any touch
  const std::string flags = VmFlagsOf(a.get());
  ASSERT_FALSE(flags.empty()) << "no mapping holds the array";
  EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
}

TEST(HugePageArray, SmallAndEmptyArraysArePlain) {
  std::shared_ptr<uint8_t[]> empty = MakeHugePageArray<uint8_t>(0);
  EXPECT_NE(empty, nullptr);
  std::shared_ptr<uint64_t[]> small = MakeHugePageArray<uint64_t>(100);
  for (size_t i = 0; i < 100; ++i) small[i] = i * i;
  EXPECT_EQ(small[99], 99u * 99u);
}

TEST(HugePageArray, ManyArraysComeAndGo) {
  // What a table's growth and copy-on-write do: allocate and free chunks
  // repeatedly, keeping some; each is usable and the kept ones aligned.
  std::vector<std::shared_ptr<float[]>> kept;
  for (int round = 0; round < 20; ++round) {
    std::shared_ptr<float[]> a = MakeHugePageArray<float>(600'000);
    a[599'999] = static_cast<float>(round);
    EXPECT_EQ(a[599'999], static_cast<float>(round));
    if (round % 4 == 0) kept.push_back(a);
  }
  EXPECT_EQ(kept.size(), 5u);
  for (const auto& a : kept) EXPECT_TRUE(Aligned(a.get()));
}

}  // namespace
}  // namespace radish::index
