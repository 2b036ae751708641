// The LocalBackend's options (local_backend.h), apart from the backend so
// that IndexOptions (index.h) can hold them without its implementation.
#ifndef RADISH_INDEX_BACKEND_LOCAL_BACKEND_OPTIONS_H_
#define RADISH_INDEX_BACKEND_LOCAL_BACKEND_OPTIONS_H_

#include <cstddef>
#include <functional>
#include <string>

#include "index/descriptor_record.h"

namespace radish::index {

struct LocalBackendOptions {
  // Pre-filter factory string (search/factory.h). Hierarchical clustering
  // reached recall@10 0.994 at 1M descriptors with p50 1.3 ms, where the
  // kd-tree stayed near 0.92 (docs/performance.md).
  std::string prefilter =
      "flann-hc:branching=32,trees=4,leaf=100,checks=1024,walks=1,pivot_bits="
      "auto";
  // Below this many items no proposal is made: every search scans exactly
  // (cheaper than FLANN).
  size_t prefilter_min_items = 2000;
  // Rebuild once this many items (at least rebuild_min_pending, and this
  // fraction of the set) were written or deleted since the last build.
  size_t rebuild_min_pending = 1024;
  double rebuild_fraction = 0.02;
  // Rebuild on a background thread (false: inside the write call, for tests).
  bool background_rebuild = true;
  // When set, sees every record the store holds as the backend loads it
  // (one pass over the store for both, e.g. the service's tag index), under
  // the backend's locks: it must not call the index. Not called for writes.
  std::function<void(const DescriptorRecord&)> on_load;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_BACKEND_LOCAL_BACKEND_OPTIONS_H_
