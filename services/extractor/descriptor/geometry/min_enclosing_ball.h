// Exact minimum enclosing ball of a point set (SPEC §1.2): Welzl's algorithm
// with Gärtner's move-to-front and pivoting heuristics.
#ifndef RADISH_DESCRIPTOR_GEOMETRY_MIN_ENCLOSING_BALL_H_
#define RADISH_DESCRIPTOR_GEOMETRY_MIN_ENCLOSING_BALL_H_

#include <span>

#include "services/extractor/descriptor/geometry/vec3.h"

namespace radish {

struct Ball {
  Vec3 center;
  double radius = 0;
};

// The smallest ball containing every point. An empty span gives radius 0 at
// the origin; one point (or all equal) gives radius 0 at that point.
// Deterministic: the same points in the same order give the same ball.
Ball MinEnclosingBall(std::span<const Vec3> points);

}  // namespace radish

#endif  // RADISH_DESCRIPTOR_GEOMETRY_MIN_ENCLOSING_BALL_H_
