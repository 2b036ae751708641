// Describe(): mesh -> the hybrid global + local radial distance descriptor
// (spec §1): normalise into the unit ball, align, G from the triangles, gray
// per vertex, 13 rendered views, 36 Zernike magnitudes per view.
//
// A Describer owns one Renderer and its scratch buffers: use one per worker
// thread (the EGL context is bound to the creating thread) and reuse it.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_DESCRIBE_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_DESCRIBE_H_

#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/moments/zernike.h"
#include "services/extractor/descriptor/record/poses.h"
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
  // With several frames the mesh is read and normalised once, then aligned,
  // and G and L computed, once per frame: the result is the concatenation of
  // Describe() with align = each frame, bit for bit (before sqrt_values).
  absl::StatusOr<Descriptor> Describe(Mesh mesh, const DescriptorParams& params,
                                      StageTimes* times = nullptr);

  // One descriptor per element R of CubeGroup(group_size), in its order: the
  // descriptor of R * (the normalised, aligned mesh), with the same params and
  // facts. Element 0 (the identity) is Describe(mesh, params) bit for bit.
  // kRendered renders 13 views per pose; kPermutedViews renders 26 once and
  // permutes their Zernike rows (poses.h), which matches kRendered up to pixel
  // sampling (bounds: describe_poses_test.cc). G is computed per pose the
  // same way by both. times sums each stage over the poses.
  // sqrt_values applies to every pose. InvalidArgumentError for a group size
  // other than 1, 24 or 48, for params with several frames ("poses need a
  // single frame"), or as Describe().
  absl::StatusOr<std::vector<Descriptor>> DescribePoses(
      Mesh mesh, const DescriptorParams& params, int group_size,
      PoseMethod method = PoseMethod::kPermutedViews,
      StageTimes* times = nullptr);

  // The same normalisation and alignment as Describe(), then the 13 views;
  // with several frames, the views of the first (params.align).
  absl::StatusOr<RenderedViews> RenderViews(Mesh mesh,
                                            const DescriptorParams& params);

  std::string renderer_name() const { return renderer_->Name(); }

 private:
  explicit Describer(std::unique_ptr<Renderer> renderer);
  // Validates, then normalises in place; fills facts.
  absl::Status Normalise(Mesh& mesh, const DescriptorParams& params,
                         MeshFacts* facts, StageTimes* times);
  // Rotates a normalised mesh into `align`'s frame; adds to the stage times.
  void Align(Mesh& mesh, Alignment align, StageTimes* times);
  // Normalise, then Align to params.align.
  absl::Status Prepare(Mesh& mesh, const DescriptorParams& params,
                       MeshFacts* facts, StageTimes* times);
  // G and L of a prepared mesh into d; adds to the stage times.
  absl::Status DescribePrepared(const Mesh& mesh,
                                const DescriptorParams& params, Descriptor& d,
                                StageTimes* times);
  // Renders `views` of a prepared mesh into images_ and writes one row of
  // Zernike magnitudes per view into rows.
  absl::Status ViewMoments(const Mesh& mesh, const DescriptorParams& params,
                           std::span<const ViewCamera> views,
                           std::vector<float>& rows, StageTimes* times);
  const ZernikeMoments& ZernikeFor(int width);

  std::unique_ptr<Renderer> renderer_;
  std::map<int, std::unique_ptr<ZernikeMoments>> zernike_by_width_;
  std::vector<float> images_;  // reused across calls
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_DESCRIBE_H_
