// Pose variants of a descriptor (docs/retrieval.md, "Pose-tolerant
// matching"): the signed axis permutations, the cube group, that PCA leaves
// ambiguous, and how each one permutes the 13 view axes.
//
// A pose R acts after normalisation and alignment: the posed mesh is R * p.
// Rendering R * M from standard camera i sees (R^T right_i) . p, so it is
// rendering M from a camera looking along R^T d_i, which for a signed
// permutation is +d_j or -d_j for exactly one view j (the 13 axes are the
// cube's 4 body diagonals, 3 face axes and 6 edge axes). The two images differ
// only by an in-plane rotation or reflection, which Zernike magnitudes ignore.
//
// Thread-safe (pure functions and immutable tables).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_POSES_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_POSES_H_

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/record/vec3.h"
#include "services/extractor/descriptor/record/views.h"

namespace radish {

enum class PoseMethod {
  kRendered,       // the reference: rotate the mesh and render each pose
  kPermutedViews,  // render 26 views once, permute their Zernike rows
};

// True for the sizes CubeGroup accepts: 1, 24 and 48.
bool IsValidPoseGroupSize(int size);

// The signed permutation matrices: the identity first, then the rest of the
// 24 proper rotations (det +1), then their 24 mirror images (det -1, the
// same order). size 1 is the identity alone, 24 the rotations, 48 all; each
// is a prefix of the next. Any other size gives an empty vector.
std::vector<Mat3> CubeGroup(int size);

// The 26 cameras kPermutedViews renders: the 13 standard views, then their
// opposites (view 13 + i looks along -d_i, with right = -right_i and
// up = up_i, so still cross(right, up) = toward_camera).
inline constexpr int kPosedViewCount = 2 * kViewCount;
const std::array<ViewCamera, kPosedViewCount>& StandardAndOppositeViews();

// For each standard view i, the camera of StandardAndOppositeViews() whose
// image of M matches the image of R * M from view i up to an in-plane
// rotation or reflection: j if R^T d_i is along +d_j, 13 + j if along -d_j.
using PosedViewMap = std::array<int, kViewCount>;

// InvalidArgumentError when R does not map every view axis onto a view axis
// (R is not a signed permutation).
absl::StatusOr<PosedViewMap> MapViews(const Mat3& pose);

// MapViews of every element of CubeGroup(48), in its order; computed once.
const std::vector<PosedViewMap>& CubeGroupViewMaps();

// A pose of a whole record, as a permutation of its values: the record of
// R * mesh is posed[i] = record[permutation[i]], G's values first, then L's.
using RecordPermutation = std::vector<uint32_t>;

// One permutation per element of CubeGroup(params.pose_group), identity
// first, for records that can be posed without their mesh (26 views, a
// cube-map G, one frame; descriptor.h): the cube-map cells move by
// CubeCellPermutation, view i's Zernike row by the 26-view map (i's
// opposite follows i), and the rotation-invariant harmonic values stay.
// Exact up to pixel sampling, as kPermutedViews. Empty for params whose
// pose_group is 1 or that fail ValidateParams.
std::vector<RecordPermutation> RecordPosePermutations(
    const DescriptorParams& params);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_POSES_H_
