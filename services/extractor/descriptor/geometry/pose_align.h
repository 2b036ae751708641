// Pose alignment about the origin (SPEC §1.3): none, PCA of the referenced
// vertices, or continuous PCA (area-weighted covariance integrated exactly
// over each triangle). The result is a proper rotation whose rows are the new
// x, y, z axes.
#ifndef RADISH_DESCRIPTOR_GEOMETRY_POSE_ALIGN_H_
#define RADISH_DESCRIPTOR_GEOMETRY_POSE_ALIGN_H_

#include <string_view>

#include "services/extractor/descriptor/geometry/vec3.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

enum class Alignment { kNone, kPca, kCpca };

std::string_view AlignmentName(Alignment a);  // "none", "pca", "cpca"
// Returns false for an unknown name.
bool ParseAlignment(std::string_view name, Alignment* out);

// The rotation that aligns the mesh (identity for kNone). Deterministic.
Mat3 ComputeAlignment(const Mesh& mesh, Alignment alignment);

}  // namespace radish

#endif  // RADISH_DESCRIPTOR_GEOMETRY_POSE_ALIGN_H_
