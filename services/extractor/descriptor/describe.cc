#include "services/extractor/descriptor/describe.h"

#include <chrono>
#include <utility>

#include "services/extractor/descriptor/geometry/local_centres.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/geometry/pose_align.h"
#include "services/extractor/descriptor/geometry/radial_histogram.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/render/views.h"

namespace radish {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start)
      .count();
}

}  // namespace

absl::StatusOr<std::unique_ptr<Describer>> Describer::Create(
    RendererKind kind) {
  absl::StatusOr<std::unique_ptr<Renderer>> renderer = CreateRenderer(kind);
  if (!renderer.ok()) return renderer.status();
  return std::unique_ptr<Describer>(new Describer(*std::move(renderer)));
}

Describer::Describer(std::unique_ptr<Renderer> renderer)
    : renderer_(std::move(renderer)) {}

const ZernikeMoments& Describer::ZernikeFor(int width) {
  std::unique_ptr<ZernikeMoments>& z = zernike_by_width_[width];
  if (!z) z = std::make_unique<ZernikeMoments>(width);
  return *z;
}

absl::Status Describer::Prepare(Mesh& mesh, const DescriptorParams& params,
                                MeshFacts* facts, StageTimes* times) {
  if (absl::Status s = ValidateParams(params); !s.ok()) return s;
  // Callers may build meshes in memory: the same checks as after a read, with
  // no size limits beyond the defaults.
  if (absl::Status s = ValidateMesh(mesh, MeshLimits{}); !s.ok()) return s;

  Clock::time_point start = Clock::now();
  const std::vector<uint32_t> used = ReferencedVertices(mesh);
  std::vector<Vec3> points;
  points.reserve(used.size());
  for (uint32_t i : used) points.push_back(mesh.vertices[i]);
  const Ball ball = MinEnclosingBall(points);
  facts->vertices = used.size();
  facts->triangles = mesh.triangles.size();
  facts->bounding_ball = ball;
  double area = 0;
  for (const Triangle& t : mesh.triangles) area += TriangleArea(mesh, t);
  facts->total_area = area;
  // ValidateMesh refused a zero radius, so the scale is finite.
  TranslateAndScale(ball.center, 1.0 / ball.radius, mesh);
  if (times) times->normalise_ms = MsSince(start);

  start = Clock::now();
  if (params.align != Alignment::kNone) {
    Rotate(ComputeAlignment(mesh, params.align), mesh);
  }
  if (times) times->align_ms = MsSince(start);
  return absl::OkStatus();
}

absl::StatusOr<Descriptor> Describer::Describe(Mesh mesh,
                                               const DescriptorParams& params,
                                               StageTimes* times) {
  Descriptor d;
  d.params = params;
  if (absl::Status s = Prepare(mesh, params, &d.facts, times); !s.ok()) {
    return s;
  }

  Clock::time_point start = Clock::now();
  d.global = GlobalRadialHistogram(mesh, params.bin_degrees);
  if (times) times->global_ms = MsSince(start);

  start = Clock::now();
  const std::vector<float> gray =
      VertexGray(mesh, params.grid, params.gray_offset);
  const int w = params.image_size;
  if (absl::Status s =
          renderer_->Render(mesh, gray, w, StandardViews(), &images_);
      !s.ok()) {
    return s;
  }
  if (times) times->render_ms = MsSince(start);

  start = Clock::now();
  const ZernikeMoments& zernike = ZernikeFor(w);
  d.local.resize(static_cast<size_t>(kViewCount) * kZernikeCount);
  const size_t pixels = static_cast<size_t>(w) * w;
  for (int v = 0; v < kViewCount; ++v) {
    zernike.Compute(
        std::span<const float>(images_).subspan(v * pixels, pixels),
        std::span<float>(d.local).subspan(v * kZernikeCount, kZernikeCount));
  }
  if (times) times->zernike_ms = MsSince(start);
  return d;
}

absl::StatusOr<RenderedViews> Describer::RenderViews(
    Mesh mesh, const DescriptorParams& params) {
  MeshFacts facts;
  if (absl::Status s = Prepare(mesh, params, &facts, nullptr); !s.ok()) {
    return s;
  }
  RenderedViews out;
  out.width = params.image_size;
  const std::vector<float> gray =
      VertexGray(mesh, params.grid, params.gray_offset);
  if (absl::Status s = renderer_->Render(mesh, gray, out.width, StandardViews(),
                                         &out.pixels);
      !s.ok()) {
    return s;
  }
  return out;
}

}  // namespace radish
