#include "services/index/record_options.h"

#include "services/index/record_bounds.h"
#include "services/index/record_poses.h"
#include "services/index/record_profile.h"

namespace radish {

void UseRecordLibrary(index::IndexOptions* options) {
  options->pose_permutations = RecordPoses;
  options->value_bounds = RecordBounds;
  options->profile_of_records = RecordProfile;
}

}  // namespace radish
