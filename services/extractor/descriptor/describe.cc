#include "services/extractor/descriptor/describe.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <utility>

#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/geometry/cube_radial_histogram.h"
#include "services/extractor/descriptor/geometry/harmonic_shells.h"
#include "services/extractor/descriptor/geometry/local_centres.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/geometry/pose_align.h"
#include "services/extractor/descriptor/geometry/radial_histogram.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/record/views.h"

namespace radish {
namespace {

using Clock = std::chrono::steady_clock;

// Surface samples of the harmonic shell energies: 4,096 keep their noise
// below the differences between models (docs/retrieval.md) at ~2 ms.
constexpr int kHarmonicSamples = 4096;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start)
      .count();
}

// spec's values replaced by sqrt(max(v, 0)): L1 over the result is the L1 of
// square roots, which weighs small differences more.
void TakeSquareRoots(std::vector<float>& values) {
  for (float& v : values) v = std::sqrt(std::max(v, 0.0f));
}

void TakeSquareRoots(Descriptor& d) {
  TakeSquareRoots(d.global);
  TakeSquareRoots(d.local);
}

// posed.vertices = pose * mesh.vertices; posed already has mesh's triangles.
void ApplyPose(const Mesh& mesh, const Mat3& pose, Mesh& posed) {
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    posed.vertices[v] = pose * mesh.vertices[v];
  }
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

absl::Status Describer::Normalise(Mesh& mesh, const DescriptorParams& params,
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
  return absl::OkStatus();
}

void Describer::Align(Mesh& mesh, Alignment align, StageTimes* times) {
  const Clock::time_point start = Clock::now();
  if (align != Alignment::kNone) Rotate(ComputeAlignment(mesh, align), mesh);
  if (times) times->align_ms += MsSince(start);
}

absl::Status Describer::Prepare(Mesh& mesh, const DescriptorParams& params,
                                MeshFacts* facts, StageTimes* times) {
  if (absl::Status s = Normalise(mesh, params, facts, times); !s.ok()) {
    return s;
  }
  Align(mesh, params.align, times);
  return absl::OkStatus();
}

absl::Status Describer::ViewMoments(const Mesh& mesh,
                                    const DescriptorParams& params,
                                    std::span<const ViewCamera> views,
                                    std::vector<float>& rows,
                                    StageTimes* times) {
  Clock::time_point start = Clock::now();
  const std::vector<float> gray =
      VertexGray(mesh, params.grid, params.gray_offset);
  const int w = params.image_size;
  if (absl::Status s = renderer_->Render(mesh, gray, w, views, &images_);
      !s.ok()) {
    return s;
  }
  if (times) times->render_ms += MsSince(start);

  start = Clock::now();
  const ZernikeMoments& zernike = ZernikeFor(w);
  rows.resize(views.size() * kZernikeCount);
  const size_t pixels = static_cast<size_t>(w) * w;
  for (size_t v = 0; v < views.size(); ++v) {
    zernike.Compute(
        std::span<const float>(images_).subspan(v * pixels, pixels),
        std::span<float>(rows).subspan(v * kZernikeCount, kZernikeCount));
  }
  if (times) times->zernike_ms += MsSince(start);
  return absl::OkStatus();
}

absl::Status Describer::DescribePrepared(const Mesh& mesh,
                                         const DescriptorParams& params,
                                         Descriptor& d, StageTimes* times) {
  const Clock::time_point start = Clock::now();
  d.global = params.cube_cells > 0
                 ? CubeRadialHistogram(mesh, params.cube_cells)
                 : GlobalRadialHistogram(mesh, params.bin_degrees);
  if (times) times->global_ms += MsSince(start);
  const std::span<const ViewCamera> views =
      params.views == kPosedViewCount
          ? std::span<const ViewCamera>(StandardAndOppositeViews())
          : std::span<const ViewCamera>(StandardViews());
  return ViewMoments(mesh, params, views, d.local, times);
}

absl::StatusOr<Descriptor> Describer::Describe(Mesh mesh,
                                               const DescriptorParams& params,
                                               StageTimes* times) {
  if (times) *times = StageTimes{};
  Descriptor d;
  d.params = params;
  if (absl::Status s = Normalise(mesh, params, &d.facts, times); !s.ok()) {
    return s;
  }
  // Rotation-invariant: computed once, before any frame's alignment.
  std::vector<float> harmonics;
  if (params.harmonic_shells > 0) {
    const Clock::time_point start = Clock::now();
    harmonics = HarmonicShellEnergies(
        mesh,
        {params.harmonic_shells, params.harmonic_bands, kHarmonicSamples});
    for (float& v : harmonics) v *= static_cast<float>(params.harmonic_scale);
    if (times) times->global_ms += MsSince(start);
  }
  const std::vector<Alignment> frames = params.FrameAlignments();
  if (frames.size() == 1) {
    Align(mesh, frames.front(), times);
    if (absl::Status s = DescribePrepared(mesh, params, d, times); !s.ok()) {
      return s;
    }
  } else {
    d.global.reserve(params.global_size());
    d.local.reserve(params.local_size());
    Descriptor frame;
    for (size_t f = 0; f < frames.size(); ++f) {
      // Each frame aligns the normalised mesh afresh; the last one may use
      // it up.
      Mesh aligned = f + 1 < frames.size() ? mesh : std::move(mesh);
      Align(aligned, frames[f], times);
      if (absl::Status s = DescribePrepared(aligned, params, frame, times);
          !s.ok()) {
        return s;
      }
      d.global.insert(d.global.end(), frame.global.begin(), frame.global.end());
      d.local.insert(d.local.end(), frame.local.begin(), frame.local.end());
    }
  }
  if (params.sqrt_values) TakeSquareRoots(d);
  d.global.insert(d.global.end(), harmonics.begin(), harmonics.end());
  return d;
}

absl::StatusOr<std::vector<Descriptor>> Describer::DescribePoses(
    Mesh mesh, const DescriptorParams& params, int group_size,
    PoseMethod method, StageTimes* times) {
  if (!IsValidPoseGroupSize(group_size)) {
    return absl::InvalidArgumentError(
        absl::StrCat("pose group size must be 1, 24 or 48, got ", group_size));
  }
  if (params.frame_count() > 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("poses need a single frame; the parameters ask for ",
                     params.frame_count()));
  }
  if (params.views != kViewCount || params.cube_cells > 0 ||
      params.harmonic_shells > 0 || params.pose_group > 1) {
    return absl::InvalidArgumentError(
        "poses are described for spec's 13-view record only; a record of "
        "26 views and a cube-map G is posed by permuting it "
        "(RecordPosePermutations)");
  }
  if (times) *times = StageTimes{};
  Descriptor canonical;
  canonical.params = params;
  if (absl::Status s = Prepare(mesh, params, &canonical.facts, times);
      !s.ok()) {
    return s;
  }
  const std::vector<Mat3> group = CubeGroup(group_size);
  std::vector<Descriptor> out(group.size(), canonical);

  // The rendered reference: every pose described from scratch. The identity
  // is not applied, so element 0 is Describe()'s computation exactly.
  if (method == PoseMethod::kRendered) {
    Mesh posed = mesh;
    for (size_t r = 0; r < group.size(); ++r) {
      if (r > 0) ApplyPose(mesh, group[r], posed);
      if (absl::Status s = DescribePrepared(posed, params, out[r], times);
          !s.ok()) {
        return s;
      }
    }
    if (params.sqrt_values) {
      for (Descriptor& d : out) TakeSquareRoots(d);
    }
    return out;
  }

  // Permuted views: the gray values are those of the unposed mesh, which is
  // exact because the local-centre grid is symmetric under signed
  // permutations.
  std::vector<float> rows;
  if (absl::Status s =
          ViewMoments(mesh, params, StandardAndOppositeViews(), rows, times);
      !s.ok()) {
    return s;
  }
  const std::vector<PosedViewMap>& maps = CubeGroupViewMaps();
  Mesh posed = mesh;
  for (size_t r = 0; r < group.size(); ++r) {
    Clock::time_point start = Clock::now();
    if (r > 0) ApplyPose(mesh, group[r], posed);
    out[r].global = GlobalRadialHistogram(posed, params.bin_degrees);
    if (times) times->global_ms += MsSince(start);

    start = Clock::now();
    std::vector<float>& local = out[r].local;
    local.resize(static_cast<size_t>(kViewCount) * kZernikeCount);
    for (int i = 0; i < kViewCount; ++i) {
      const auto from = rows.begin() + maps[r][i] * kZernikeCount;
      std::copy(from, from + kZernikeCount, local.begin() + i * kZernikeCount);
    }
    if (times) times->zernike_ms += MsSince(start);
  }
  if (params.sqrt_values) {
    for (Descriptor& d : out) TakeSquareRoots(d);
  }
  return out;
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
