// What the index library learns from the descriptor library, in one place:
// the pose groups, value bounds and profiles of record identities. The
// service's main and the tests that stand in for it fill IndexOptions with
// the same hooks.
#ifndef RADISH_SERVICES_INDEX_RECORD_OPTIONS_H_
#define RADISH_SERVICES_INDEX_RECORD_OPTIONS_H_

#include "index/index.h"

namespace radish {

// Sets pose_permutations (RecordPoses), value_bounds (RecordBounds) and
// profile_of_records (RecordProfile).
void UseRecordLibrary(index::IndexOptions* options);

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_RECORD_OPTIONS_H_
