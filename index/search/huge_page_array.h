// Large arrays that the kernel may back with transparent huge pages.
//
// Searches read rows scattered over tables of gigabytes (a 1M-item index
// holds 5 to 6 GB of rows): with 4 KiB pages nearly every row read misses
// the TLB and walks page tables that no longer fit in cache. A 2 MiB page
// covers 420 rows of the default record, so the same reads find their
// translation cached. Kernels set to `madvise` (as the development
// machine's is) give huge pages only to ranges that ask; this asks, for
// the whole 2 MiB pages of the array (a partial last page would
// make resident memory round up). Where the kernel gives none, nothing
// changes but the alignment.
#ifndef RADISH_INDEX_SEARCH_HUGE_PAGE_ARRAY_H_
#define RADISH_INDEX_SEARCH_HUGE_PAGE_ARRAY_H_

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <type_traits>

namespace radish::index {

inline constexpr size_t kHugePageBytes = size_t{2} << 20;

// Whether large arrays ask for huge pages (on by default). One choice for
// the process, made at its start (radish-index --huge_pages): an operator
// who keeps memory in small pages (fragmentation, compaction stalls) turns
// it off. Arrays made before keep what they were given.
void SetHugePageAdvice(bool on);
bool HugePageAdvice();

// `bytes` of uninitialised memory; from kHugePageBytes up, aligned to it
// and (HugePageAdvice()) with huge pages asked for on its whole huge pages;
// smaller requests are plain malloc. free() releases it. Throws std::bad_alloc
// when none is left, as new does.
void* AllocateHugePageAligned(size_t bytes);

// An uninitialised array of `count` T (trivial types: rows, ranks) in such
// memory.
template <typename T>
std::shared_ptr<T[]> MakeHugePageArray(size_t count) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::shared_ptr<T[]>(
      static_cast<T*>(AllocateHugePageAligned(count * sizeof(T))),
      [](T* p) { std::free(p); });
}

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_HUGE_PAGE_ARRAY_H_
