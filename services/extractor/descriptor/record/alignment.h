// The alignments a descriptor frame may use (spec §1.3): only their names
// here; geometry/pose_align.h computes them from a mesh.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_ALIGNMENT_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_ALIGNMENT_H_

#include <string_view>

namespace radish {

enum class Alignment { kNone, kPca, kCpca };

std::string_view AlignmentName(Alignment a);  // "none", "pca", "cpca"
// Returns false for an unknown name.
bool ParseAlignment(std::string_view name, Alignment* out);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_ALIGNMENT_H_
