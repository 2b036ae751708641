// Hooks for the Index's tests: waiting for its background work, so a test
// sees the state after it. Not for production code, which never waits.
#ifndef RADISH_INDEX_INDEX_TESTING_H_
#define RADISH_INDEX_INDEX_TESTING_H_

#include "index/index.h"

namespace radish::index {

class IndexTesting {
 public:
  // Blocks until no pre-filter rebuild is queued or running.
  static void WaitForPrefilter(const Index& index);
  // Blocks until no background refresh of the context radii is queued or
  // running.
  static void WaitForContext(const Index& index);
};

}  // namespace radish::index

#endif  // RADISH_INDEX_INDEX_TESTING_H_
