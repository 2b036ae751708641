#include "services/extractor/descriptor/record/views.h"

#include <string>

#include "absl/strings/str_cat.h"

namespace radish {
namespace {

// "p1", "m1" or "0": a component of a view direction, for file names.
const char* ComponentName(double v) {
  if (v > 0) return "p1";
  if (v < 0) return "m1";
  return "0";
}

// A standard lookAt toward the origin. The up hint is +y, except for the view
// along +y itself, where it is -z (spec §1.6).
ViewCamera MakeCamera(const Vec3& direction) {
  const Vec3 toward = Normalized(direction);
  const Vec3 up_hint =
      (direction.x == 0 && direction.z == 0) ? Vec3{0, 0, -1} : Vec3{0, 1, 0};
  const Vec3 right = Normalized(Cross(up_hint, toward));
  const Vec3 up = Cross(toward, right);
  return ViewCamera{direction, right, up, toward};
}

std::array<ViewCamera, kViewCount> MakeStandardViews() {
  static constexpr double kDirections[kViewCount][3] = {
      {1, 1, 1}, {-1, 1, 1}, {-1, -1, 1}, {1, -1, 1}, {1, 0, 0},
      {0, 1, 0}, {0, 0, 1},  {1, 0, -1},  {0, 1, -1}, {1, 1, 0},
      {0, 1, 1}, {1, 0, 1},  {1, -1, 0}};
  std::array<ViewCamera, kViewCount> views;
  for (int i = 0; i < kViewCount; ++i) {
    views[i] =
        MakeCamera({kDirections[i][0], kDirections[i][1], kDirections[i][2]});
  }
  return views;
}

}  // namespace

const std::array<ViewCamera, kViewCount>& StandardViews() {
  static const std::array<ViewCamera, kViewCount> views = MakeStandardViews();
  return views;
}

std::string ViewName(int i) {
  if (i < 0 || i >= kViewCount) return absl::StrCat("view_", i);
  const Vec3& d = StandardViews()[i].direction;
  return absl::StrCat(absl::Dec(i, absl::kZeroPad2), "_", ComponentName(d.x),
                      "_", ComponentName(d.y), "_", ComponentName(d.z));
}

}  // namespace radish
