// Checks a COLLADA document's data arrays before assimp reads it. assimp 5.2
// reads an accessor's values without checking that its array holds them: a
// float_array with no count (or a smaller one) under an accessor that needs
// more reads past the end of a vector, which crashes the process or reads
// stray memory as coordinates (found by fuzzing). So every *_array element
// must carry a count that its content holds, and every accessor must fit in
// the array it names: offset + count x stride values. And index lists (<p>,
// <vcount>, <v>, <h>) must hold only digits and spaces: on any other
// character assimp's reader loops, appending zeros until memory runs out.
// A light scan of the text, not an XML parser: it looks at the start tags
// and the text of arrays and index lists.
//
// InvalidArgumentError naming the array or accessor; OK for what it does
// not recognise (assimp then decides).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_COLLADA_CHECK_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_COLLADA_CHECK_H_

#include <string_view>

#include "absl/status/status.h"

namespace radish {

absl::Status CheckColladaArrays(std::string_view document);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_COLLADA_CHECK_H_
