// The 13 view cameras of spec §1.6 and the image conventions every renderer
// shares, so that the EGL renderer and the CPU rasteriser agree exactly.
//
// Image layout: width x width floats, row-major, row 0 at the top.
// Pixel (row r, column c) has its centre at screen coordinates
//   sx = -1 + (2c + 1) / width,   sy = 1 - (2r + 1) / width.
// A point p projects to sx = Dot(p, right), sy = Dot(p, up) (orthographic,
// view volume [-1, 1]^2); the nearer of two surfaces is the one with the larger
// Dot(p, toward_camera).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_VIEWS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_VIEWS_H_

#include <array>
#include <string>

#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

struct ViewCamera {
  Vec3 direction;      // as listed in spec §1.6 (not normalised)
  Vec3 right;          // unit screen x axis
  Vec3 up;             // unit screen y axis
  Vec3 toward_camera;  // unit, = direction / |direction|
};

inline constexpr int kViewCount = 13;

// The 13 cameras in spec order, each a standard lookAt toward the origin:
// toward_camera = direction / |direction|, right = normalize(cross(up_hint,
// toward_camera)), up = cross(toward_camera, right), with up_hint +y, and -z
// for the view (0, 1, 0). So cross(right, up) = toward_camera.
const std::array<ViewCamera, kViewCount>& StandardViews();

// A file-name-friendly name for view i, e.g. "00_p1_p1_p1" for (1, 1, 1).
std::string ViewName(int i);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_VIEWS_H_
