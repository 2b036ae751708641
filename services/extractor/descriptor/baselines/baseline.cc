#include "services/extractor/descriptor/baselines/baseline.h"

#include <array>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/baselines/baseline_entry.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {
namespace {

// Every baseline, in Baselines() order: one line per baseline file.
const std::array<const BaselineEntry*, 4>& Entries() {
  static const std::array<const BaselineEntry*, 4> kEntries = {
      &D2Baseline(),
      &ShellBaseline(),
      &SectorBaseline(),
      &SpiderBaseline(),
  };
  return kEntries;
}

const std::array<BaselineSpec, 4>& Specs() {
  static const std::array<BaselineSpec, 4> kSpecs = [] {
    std::array<BaselineSpec, 4> specs;
    for (size_t i = 0; i < specs.size(); ++i) specs[i] = Entries()[i]->spec;
    return specs;
  }();
  return kSpecs;
}

const BaselineEntry* FindEntry(std::string_view name) {
  for (const BaselineEntry* e : Entries()) {
    if (e->spec.name == name) return e;
  }
  return nullptr;
}

absl::Status UnknownBaseline(std::string_view name) {
  std::string known;
  for (const BaselineSpec& s : Specs()) {
    absl::StrAppend(&known, known.empty() ? "" : ", ", std::string(s.name));
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "unknown baseline descriptor \"", std::string(name), "\" (", known, ")"));
}

}  // namespace

std::span<const BaselineSpec> Baselines() { return Specs(); }

const BaselineSpec* FindBaseline(std::string_view name) {
  for (const BaselineSpec& s : Specs()) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::string BaselineParamsKey(const BaselineSpec& spec, Alignment align) {
  std::string key(spec.params);
  if (spec.pose_dependent)
    absl::StrAppend(&key, ",align=", std::string(AlignmentName(align)));
  return key;
}

absl::Status NormaliseForBaseline(Mesh& mesh, Alignment align,
                                  MeshFacts* facts) {
  if (absl::Status s = ValidateMesh(mesh, MeshLimits{}); !s.ok()) return s;
  const std::vector<uint32_t> used = ReferencedVertices(mesh);
  std::vector<Vec3> points;
  points.reserve(used.size());
  for (uint32_t i : used) points.push_back(mesh.vertices[i]);
  const Ball ball = MinEnclosingBall(points);
  if (facts != nullptr) {
    facts->vertices = used.size();
    facts->triangles = mesh.triangles.size();
    facts->total_area = 0;
    for (const Triangle& t : mesh.triangles) {
      facts->total_area += TriangleArea(mesh, t);
    }
    facts->bounding_ball = ball;
  }
  // ValidateMesh refused a zero radius, so the scale is finite.
  TranslateAndScale(ball.center, 1.0 / ball.radius, mesh);
  double area = 0;
  for (const Triangle& t : mesh.triangles) area += TriangleArea(mesh, t);
  if (!(area > 0)) {
    return absl::InvalidArgumentError(
        "mesh has zero surface area (every triangle is degenerate)");
  }
  if (align != Alignment::kNone) Rotate(ComputeAlignment(mesh, align), mesh);
  return absl::OkStatus();
}

absl::StatusOr<std::vector<float>> DescribeBaseline(
    std::string_view name, Mesh mesh, const BaselineOptions& options,
    MeshFacts* facts) {
  const BaselineEntry* e = FindEntry(name);
  if (!e) return UnknownBaseline(name);
  // Alignment cannot change a rotation-invariant feature; skipping it saves
  // the work and keeps those features independent of the option.
  const Alignment align =
      e->spec.pose_dependent ? options.align : Alignment::kNone;
  if (absl::Status s = NormaliseForBaseline(mesh, align, facts); !s.ok()) {
    return s;
  }
  return e->describe(mesh);
}

absl::StatusOr<std::vector<float>> BaselineRecordVector(
    std::string_view name, std::span<const float> feature) {
  const BaselineEntry* e = FindEntry(name);
  if (!e) return UnknownBaseline(name);
  if (feature.size() != static_cast<size_t>(e->spec.size)) {
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(name), " features have ", e->spec.size,
                     " values; got ", feature.size()));
  }
  if (e->embed == nullptr) {
    return std::vector<float>(feature.begin(), feature.end());
  }
  return e->embed(feature);
}

absl::StatusOr<double> BaselineDistance(std::string_view name,
                                        std::span<const float> a,
                                        std::span<const float> b) {
  const BaselineEntry* e = FindEntry(name);
  if (!e) return UnknownBaseline(name);
  const size_t size = static_cast<size_t>(e->spec.size);
  if (a.size() != size || b.size() != size) {
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(name), " features have ", size,
                     " values; got ", a.size(), " and ", b.size()));
  }
  return e->distance(a, b);
}

}  // namespace radish
