// The pose group of a record identity, for IndexOptions::pose_permutations:
// the index library knows rows, the descriptor library which rows are the
// same model in another pose (RecordPosePermutations, poses.h).
#ifndef RADISH_SERVICES_INDEX_RECORD_POSES_H_
#define RADISH_SERVICES_INDEX_RECORD_POSES_H_

#include <cstdint>
#include <vector>

#include "index/descriptor_record.h"

namespace radish {

// The row permutations of the hybrid record's pose group; empty for other
// kinds, unparsable keys and records without a pose group.
std::vector<std::vector<uint32_t>> RecordPoses(
    const index::DescriptorIdentity& identity);

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_RECORD_POSES_H_
