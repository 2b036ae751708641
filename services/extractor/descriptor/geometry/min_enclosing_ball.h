// Exact minimum enclosing ball of a point set (spec §1.2): Welzl's algorithm
// with Gärtner's move-to-front and pivoting heuristics ("Fast and robust
// smallest enclosing balls", ESA 1999), computed in double precision.
//
// Robustness: the support set (at most 4 points) is kept as an orthogonal
// basis built incrementally (Gärtner's scheme, modified Gram-Schmidt applied
// twice). A point counts as outside only if its squared distance from the
// centre exceeds the squared radius by more than a relative 1e-13, and a
// point whose distance from the affine hull of the support is below 1e-10 of
// its distance from the first support point is not added to the support (no
// ball near the current one has them all on its boundary; duplicates,
// collinear and coplanar sets reach this). The returned radius is the largest
// distance from the returned centre, measured in the caller's coordinates, so
// every input point is contained up to the rounding of that distance. Points
// are shifted by their bounding-box centre internally, so sets far from the
// origin lose no more precision than their coordinates carry.
//
// Thread-safe (no shared state). A few linear passes over the points in
// practice (pivoting needs few rounds); O(n) extra memory.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_MIN_ENCLOSING_BALL_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_MIN_ENCLOSING_BALL_H_

#include <span>

#include "services/extractor/descriptor/record/ball.h"
#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

// The smallest ball containing every point. An empty span gives radius 0 at
// the origin; one point (or all equal) gives radius 0 at that point.
// Deterministic: the same points in the same order give the same ball (a
// permutation gives the same ball up to rounding). Points must be finite.
Ball MinEnclosingBall(std::span<const Vec3> points);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_MIN_ENCLOSING_BALL_H_
