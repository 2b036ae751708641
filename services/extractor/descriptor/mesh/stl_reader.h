// Reads STL (ASCII and binary) into radish's triangle soup, with a parser of
// radish's own (spec §1.1 allows one where OpenMesh cannot read a format
// correctly).
//
// OpenMesh 9's STL reader drops degenerate facets (two equal corners), which
// spec §1.1 keeps as zero-area triangles, maps a NaN corner onto an existing
// vertex (its vertex map cannot order NaN), so the NaN check never sees it,
// reads a truncated ASCII file as if it were whole, and needs to be told
// whether a stream is binary. This reader keeps every facet, reports NaN
// corners, and detects truncation: an ASCII file must close its facets and
// end with "endsolid"; a binary file must be exactly 84 + 50 * count bytes.
//
// Corners with bit-equal positions (+0 and -0 alike) are merged into one
// vertex, in order of first appearance, as OpenMesh does: STL has no shared
// vertices, and the per-vertex statistics (PCA, local gray values) should see
// each point once. Non-finite corners are never merged. Thread-safe.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_STL_READER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_STL_READER_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

// ASCII when the bytes look like ASCII STL (LooksLikeAsciiStl in sniff.h),
// binary otherwise. ASCII facets with more than 3 vertices are
// fan-triangulated. Errors are InvalidArgumentError.
absl::StatusOr<Mesh> ReadStl(std::string_view bytes, const MeshLimits& limits);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_STL_READER_H_
