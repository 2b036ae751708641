#include "services/index/record_poses.h"

#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/record/poses.h"

namespace radish {

std::vector<std::vector<uint32_t>> RecordPoses(
    const index::DescriptorIdentity& identity) {
  if (identity.version != kDescriptorVersion) return {};
  absl::StatusOr<DescriptorParams> params = ParseParamsKey(identity.params);
  if (!params.ok()) return {};
  return RecordPosePermutations(*params);
}

}  // namespace radish
