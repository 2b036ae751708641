// Pose alignment about the origin (spec §1.3): none, PCA of the referenced
// vertices, or continuous PCA (Vranić: the area-weighted covariance of the
// surface, integrated exactly over each triangle). The result is a proper
// rotation (det +1) whose rows are the new x, y, z axes: the aligned point is
// R * p.
//
// Axes: the eigenvector of the largest eigenvalue of the covariance becomes
// +x, the second +y, and z = x × y.
//   - pca: covariance of the referenced vertices (each counted once) about
//     their mean.
//   - cpca: (1/A) ∫_S (p - m)(p - m)ᵀ dA about the surface centroid m, using
//     ∫_T x xᵀ dA = A/12 (a aᵀ + b bᵀ + c cᵀ + s sᵀ), s = a + b + c.
// Signs: for both methods, x and y point where the area-weighted third moment
// of the surface along them, ∫_S (u · p)³ dA measured from the origin (the
// ball centre after normalisation), is positive; exact per triangle as
// A/10 · h3(u_a, u_b, u_c), h3 the complete homogeneous symmetric polynomial
// of degree 3. z's sign follows from z = x × y, so its moment may be negative.
//
// Ambiguities, broken deterministically:
//   - Eigenvalues within 1e-9 · λmax of each other span a plane (or all of
//     space) with no preferred axes, and the solver's choice inside it is
//     rounding noise. All three tied: x, y start as the world x, y axes. Two
//     tied: the distinct eigenvector is kept, and the axis in the tied plane
//     is the projection onto it of the world axis least aligned with the
//     distinct eigenvector (lowest index on a tie); the third completes the
//     right-handed frame. (Largest two tied: x is that projection; smallest
//     two tied: y is.)
//   - A third moment no larger than 1e-9 times the same integral taken with
//     |u · p| (the scale of its rounding noise) has no reliable sign, e.g.
//     for a centrally symmetric shape: the axis is then flipped so that its
//     largest-magnitude world component (lowest index on a tie) is positive.
//   - A mesh with no referenced vertex (pca) or zero area (cpca) has a zero
//     covariance, so all eigenvalues are tied (above).
// So a cube or a sphere aligns to the identity, reproducibly but (as no rule
// could be) not rotation-invariantly.
//
// Thread-safe (pure functions).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_POSE_ALIGN_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_POSE_ALIGN_H_

#include <string_view>

#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/record/alignment.h"
#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

// The rotation that aligns the mesh (identity for kNone). Deterministic: the
// same mesh gives a bit-identical rotation.
Mat3 ComputeAlignment(const Mesh& mesh, Alignment alignment);

// The pieces ComputeAlignment uses, exposed for tests and diagnostics.
// Covariance of the referenced vertices about their mean (zero if none).
Mat3 VertexCovariance(const Mesh& mesh);
// (1/A) ∫_S (p - m)(p - m)ᵀ dA about the surface centroid m (zero if A = 0).
Mat3 SurfaceCovariance(const Mesh& mesh);
// ∫_S (axis · p)³ dA, measured from the origin.
double SurfaceThirdMoment(const Mesh& mesh, const Vec3& axis);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_POSE_ALIGN_H_
