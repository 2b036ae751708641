// How a LogStore (log_store.h) is opened, apart from the store so that
// IndexOptions (index.h) can hold it without the store's implementation.
#ifndef RADISH_INDEX_STORAGE_LOG_STORE_OPTIONS_H_
#define RADISH_INDEX_STORAGE_LOG_STORE_OPTIONS_H_

#include <cstdint>

namespace radish::index {

class FileEnv;

struct LogStoreOptions {
  // File access; nullptr means FileEnv::Posix(). Not owned.
  FileEnv* env = nullptr;
  // Background compaction once the log exceeds this many bytes and the last
  // snapshot; 0 = only on explicit Compact().
  uint64_t compact_log_bytes = uint64_t{256} << 20;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_LOG_STORE_OPTIONS_H_
