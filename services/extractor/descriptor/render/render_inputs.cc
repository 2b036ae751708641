#include "services/extractor/descriptor/render/render_inputs.h"

#include <cstddef>
#include <cstdint>

#include "absl/strings/str_cat.h"

namespace radish {

absl::Status CheckRenderInputs(const Mesh& mesh, std::span<const float> gray,
                               int width, int max_width) {
  if (width < 1 || width > max_width) {
    return absl::InvalidArgumentError(absl::StrCat(
        "image width must be in [1, ", max_width, "], got ", width));
  }
  const size_t vertex_count = mesh.vertices.size();
  if (gray.size() != vertex_count) {
    return absl::InvalidArgumentError(absl::StrCat(
        "gray has ", gray.size(), " values for ", vertex_count, " vertices"));
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (uint32_t v : mesh.triangles[t]) {
      if (v >= vertex_count) {
        return absl::InvalidArgumentError(absl::StrCat(
            "triangle ", t, " refers to vertex ", v, " of ", vertex_count));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace radish
