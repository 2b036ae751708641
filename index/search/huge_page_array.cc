#include "index/search/huge_page_array.h"

#include <sys/mman.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace radish::index {
namespace {

std::atomic<bool> huge_page_advice{true};

}  // namespace

void SetHugePageAdvice(bool on) { huge_page_advice.store(on); }
bool HugePageAdvice() { return huge_page_advice.load(); }

void* AllocateHugePageAligned(size_t bytes) {
  if (bytes < kHugePageBytes) {
    // Too small to hold a huge page: aligning it would only waste address
    // space.
    void* p = std::malloc(bytes == 0 ? 1 : bytes);
    if (p == nullptr) throw std::bad_alloc();
    return p;
  }
  // aligned_alloc wants a multiple of the alignment; the rounding is address
  // space only (pages never touched are never resident).
  const size_t rounded =
      (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
  void* p = std::aligned_alloc(kHugePageBytes, rounded);
  if (p == nullptr) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  // Advice only: a kernel without transparent huge pages refuses it, and the
  // memory works as it is.
  if (HugePageAdvice()) {
    madvise(p, bytes / kHugePageBytes * kHugePageBytes, MADV_HUGEPAGE);
  }
#endif
  return p;
}

}  // namespace radish::index
