// The process's allocator as searches over a large index need it.
//
// FLANN's hierarchical-clustering search allocates, per query, a heap that
// reserves one entry per stored item (16 MB at 1M items) and a bitset of
// every item. On a thread with its own glibc arena that heap is mapped and
// unmapped query after query, each time faulting its pages in again: at 1M
// items a search thread ran a third as fast as its measured latency allowed,
// while the main thread's arena kept the memory (docs/performance.md,
// "Against a tuned FAISS"). One arena keeps the memory for every thread;
// glibc's per-thread caches still serve small allocations without its lock.
#ifndef RADISH_INDEX_SEARCH_SEARCH_ALLOCATOR_H_
#define RADISH_INDEX_SEARCH_SEARCH_ALLOCATOR_H_

namespace radish::index {

// Call once at the start of main, before threads start: every thread then
// allocates from glibc's main arena (mallopt(M_ARENA_MAX, 1)). Returns false
// where that cannot be set (not glibc, or mallopt refused); the process
// works either way, only slower at scale.
bool UseOneMallocArena();

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_SEARCH_ALLOCATOR_H_
