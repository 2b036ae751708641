// Describe(): mesh -> the hybrid global + local radial distance descriptor
// (SPEC §1): normalise into the unit ball, align, G from the triangles, gray
// per vertex, 13 rendered views, 36 Zernike magnitudes per view.
//
// A Describer owns one Renderer and its scratch buffers: use one per worker
// thread (the EGL context is bound to the creating thread) and reuse it.
#ifndef RADISH_DESCRIPTOR_DESCRIBE_H_
#define RADISH_DESCRIPTOR_DESCRIBE_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/extractor/descriptor/descriptor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/moments/zernike.h"
#include "services/extractor/descriptor/render/renderer.h"

namespace radish {

// Wall time of each pipeline stage of one Describe() call, in milliseconds.
struct StageTimes {
  double normalise_ms = 0;  // minimum enclosing ball, translate and scale
  double align_ms = 0;
  double global_ms = 0;
  double render_ms = 0;  // gray values and the 13 views
  double zernike_ms = 0;
};

// The 13 rendered views of a mesh, as Describe() sees them.
struct RenderedViews {
  int width = 0;
  std::vector<float> pixels;  // kViewCount * width * width, view-major
};

class Describer {
 public:
  static absl::StatusOr<std::unique_ptr<Describer>> Create(
      RendererKind kind = RendererKind::kAuto);

  // Validates params and mesh first (InvalidArgumentError, nothing computed).
  absl::StatusOr<Descriptor> Describe(Mesh mesh, const DescriptorParams& params,
                                      StageTimes* times = nullptr);

  // The same normalisation and alignment as Describe(), then the 13 views.
  absl::StatusOr<RenderedViews> RenderViews(Mesh mesh,
                                            const DescriptorParams& params);

  std::string renderer_name() const { return renderer_->Name(); }

 private:
  explicit Describer(std::unique_ptr<Renderer> renderer);
  // Normalises and aligns in place; fills facts.
  absl::Status Prepare(Mesh& mesh, const DescriptorParams& params,
                       MeshFacts* facts, StageTimes* times);
  const ZernikeMoments& ZernikeFor(int width);

  std::unique_ptr<Renderer> renderer_;
  std::map<int, std::unique_ptr<ZernikeMoments>> zernike_by_width_;
  std::vector<float> images_;  // reused across calls
};

}  // namespace radish

#endif  // RADISH_DESCRIPTOR_DESCRIBE_H_
