// Argument checks shared by the renderers, so that both refuse the same
// inputs with the same messages.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDER_INPUTS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDER_INPUTS_H_

#include <span>

#include "absl/status/status.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

// InvalidArgumentError unless 1 <= width <= max_width, gray has one value per
// vertex and every triangle names existing vertices.
absl::Status CheckRenderInputs(const Mesh& mesh, std::span<const float> gray,
                               int width, int max_width);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDER_INPUTS_H_
