#include "services/extractor/descriptor/record/poses.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/record/cube_cells.h"
#include "services/extractor/descriptor/record/zernike_layout.h"

namespace radish {
namespace {

Vec3 TransposeTimes(const Mat3& a, const Vec3& v) {
  Vec3 out;
  for (int c = 0; c < 3; ++c) {
    out[c] = a.m[0][c] * v.x + a.m[1][c] * v.y + a.m[2][c] * v.z;
  }
  return out;
}

std::array<ViewCamera, kPosedViewCount> MakeStandardAndOppositeViews() {
  std::array<ViewCamera, kPosedViewCount> views;
  for (int i = 0; i < kViewCount; ++i) {
    const ViewCamera& c = StandardViews()[i];
    views[i] = c;
    views[kViewCount + i] = ViewCamera{-1.0 * c.direction, -1.0 * c.right, c.up,
                                       -1.0 * c.toward_camera};
  }
  return views;
}

std::vector<PosedViewMap> MakeCubeGroupViewMaps() {
  std::vector<PosedViewMap> maps;
  for (const Mat3& r : CubeGroup(48)) maps.push_back(*MapViews(r));
  return maps;
}

}  // namespace

bool IsValidPoseGroupSize(int size) {
  return size == 1 || size == 24 || size == 48;
}

std::vector<Mat3> CubeGroup(int size) {
  if (!IsValidPoseGroupSize(size)) return {};
  // Even permutations first, so that with no sign flipped the identity leads.
  static constexpr int kPerms[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1},
                                       {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
  std::vector<Mat3> proper, mirror;
  for (int p = 0; p < 6; ++p) {
    for (int s = 0; s < 8; ++s) {
      Mat3 m;
      double det = p < 3 ? 1 : -1;
      for (int r = 0; r < 3; ++r) {
        const double sign = (s >> r) & 1 ? -1 : 1;
        for (int c = 0; c < 3; ++c) m.m[r][c] = c == kPerms[p][r] ? sign : 0;
        det *= sign;
      }
      (det > 0 ? proper : mirror).push_back(m);
    }
  }
  std::vector<Mat3> out = proper;
  if (size == 1) out.resize(1);
  if (size == 48) out.insert(out.end(), mirror.begin(), mirror.end());
  return out;
}

const std::array<ViewCamera, kPosedViewCount>& StandardAndOppositeViews() {
  static const std::array<ViewCamera, kPosedViewCount> views =
      MakeStandardAndOppositeViews();
  return views;
}

absl::StatusOr<PosedViewMap> MapViews(const Mat3& pose) {
  // The listed directions have different lengths: compare unit vectors.
  constexpr double kParallel = 1 - 1e-9;
  PosedViewMap map;
  for (int i = 0; i < kViewCount; ++i) {
    const Vec3 seen =
        Normalized(TransposeTimes(pose, StandardViews()[i].direction));
    int found = -1;
    for (int j = 0; j < kViewCount && found < 0; ++j) {
      const double cos = Dot(seen, Normalized(StandardViews()[j].direction));
      if (cos > kParallel) found = j;
      if (cos < -kParallel) found = kViewCount + j;
    }
    if (found < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("pose maps view ", i, " (", ViewName(i),
                       ") onto no view axis: not a signed permutation"));
    }
    map[i] = found;
  }
  return map;
}

const std::vector<PosedViewMap>& CubeGroupViewMaps() {
  static const std::vector<PosedViewMap> maps = MakeCubeGroupViewMaps();
  return maps;
}

std::vector<RecordPermutation> RecordPosePermutations(
    const DescriptorParams& params) {
  if (params.pose_group <= 1 || !ValidateParams(params).ok()) return {};
  const std::vector<Mat3> group = CubeGroup(params.pose_group);
  const std::vector<PosedViewMap>& maps = CubeGroupViewMaps();
  const size_t cells = params.frame_global_size();
  const size_t global = params.global_size();
  std::vector<RecordPermutation> out;
  out.reserve(group.size());
  for (size_t r = 0; r < group.size(); ++r) {
    RecordPermutation p(global + params.local_size());
    const std::vector<int> g = CubeCellPermutation(group[r], params.cube_cells);
    for (size_t c = 0; c < cells; ++c) p[c] = g[c];
    for (size_t h = cells; h < global; ++h) p[h] = h;
    for (int i = 0; i < kPosedViewCount; ++i) {
      // View 13 + i looks along -d_i, so it maps to the opposite of i's.
      const int base = maps[r][i % kViewCount];
      const int from =
          i < kViewCount ? base : (base + kViewCount) % kPosedViewCount;
      for (int m = 0; m < kZernikeCount; ++m) {
        p[global + i * kZernikeCount + m] = global + from * kZernikeCount + m;
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace radish
