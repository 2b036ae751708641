// GLB files whose mesh is Draco-compressed (KHR_draco_mesh_compression),
// encoded with Debian's libdraco, for the glTF reader's tests.
#ifndef RADISH_TESTS_TESTING_DRACO_GLB_WRITER_H_
#define RADISH_TESTS_TESTING_DRACO_GLB_WRITER_H_

#include <array>
#include <string>

#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish::testing {

struct DracoGlbOptions {
  // Bits a position coordinate is quantised to; 0: none (lossless floats,
  // Draco's sequential encoding).
  int position_bits = 16;
  std::array<double, 3> translation = {0, 0, 0};  // the node's
  // The POSITION attribute's id the extension names (a wrong one tests the
  // reader's check).
  int position_attribute_offset = 0;
};

// One node, one mesh, one Draco primitive of `mesh`'s triangles.
std::string WriteDracoGlb(const Mesh& mesh,
                          const DracoGlbOptions& options = {});

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_DRACO_GLB_WRITER_H_
