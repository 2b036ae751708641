// A DescriptorStore that keeps everything in memory and forgets it on
// destruction: for fast unit tests and throwaway indexes. Thread-safe.
#ifndef RADISH_INDEX_STORAGE_MEMORY_STORE_H_
#define RADISH_INDEX_STORAGE_MEMORY_STORE_H_

#include <memory>

#include "index/storage/store.h"

namespace radish::index {

std::unique_ptr<DescriptorStore> NewMemoryStore();

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_MEMORY_STORE_H_
