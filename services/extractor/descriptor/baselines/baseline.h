// The baseline descriptors the paper compares the hybrid descriptor with,
// behind one small interface so that benchmarks, the services and the index
// (through descriptor_kind.h) name them by string:
//
//   name     size  feature                               distance
//   d2        64   D2 shape distribution (d2.h)          L1 between PDFs
//   shell    120   120 shells (shape_histograms.h)       quadratic form
//   sector   120   120 sectors                           quadratic form
//   spider   120   6 shells × 20 sectors                 quadratic form
//
// DescribeBaseline normalises the mesh as Describe() does for the hybrid
// (spec §1.1-1.3): ValidateMesh, the minimum enclosing ball of the referenced
// vertices moved to the unit ball, then the alignment. D2 and SHELL are
// rotation invariant, so only SECTOR and SPIDER see the alignment; a stored
// feature is comparable only with one of the same name, version and
// alignment. Every feature is a deterministic function of the mesh (fixed
// seed, kBaselineSeed).
//
// Each baseline is one file (d2_baseline.cc, ...; adding one:
// baseline_entry.h). Thread-safe: the table is constant; the distance
// matrices are built once, on first use, under the static-initialisation
// guarantee.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_BASELINE_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_BASELINE_H_

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/geometry/pose_align.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

struct BaselineSpec {
  std::string_view name;  // "d2", "shell", "sector", "spider"
  // The record's version, "radish-d2/1": changes whenever the feature would.
  std::string_view version;
  // The parameters the feature was computed with, "pairs=2^20,bins=1024,...":
  // the start of the record's parameter key (BaselineParamsKey).
  std::string_view params;
  int size = 0;  // floats in the feature
  bool pose_dependent = false;
  // How the index compares two stored vectors (BaselineRecordVector) so that
  // it ranks by the baseline's distance: mean L1 over D2's feature (its
  // trapezoid bound, docs/baselines.md), L2 over the shape histograms'
  // z = Lᵀx (exactly the quadratic form).
  DescriptorMetric metric = DescriptorMetric::kMeanL1;
};

// Every baseline, in the order above.
std::span<const BaselineSpec> Baselines();
// The named baseline, or nullptr.
const BaselineSpec* FindBaseline(std::string_view name);

struct BaselineOptions {
  Alignment align = Alignment::kNone;
};

// The identity two stored features must share: spec.params, and for a
// pose-dependent baseline ",align=<name>" ("...,qf-sigma=10,align=cpca").
std::string BaselineParamsKey(const BaselineSpec& spec, Alignment align);

// Validates and normalises `mesh` in place: spec §1.1's checks, the unit
// ball, the alignment. InvalidArgumentError for everything ValidateMesh
// refuses and for a mesh whose surface has zero area. `facts`, when given,
// receives the mesh as read (as Describe() reports it for the hybrid).
absl::Status NormaliseForBaseline(Mesh& mesh, Alignment align,
                                  MeshFacts* facts = nullptr);

// The feature of the named baseline. InvalidArgumentError for an unknown name
// and for everything NormaliseForBaseline refuses.
absl::StatusOr<std::vector<float>> DescribeBaseline(
    std::string_view name, Mesh mesh, const BaselineOptions& options = {},
    MeshFacts* facts = nullptr);

// The vector the baseline's record stores for `feature` (G of a
// descriptor_kind.h record): D2's feature as it is, a shape histogram's
// z = Lᵀx (shape_histograms.h). InvalidArgumentError for an unknown name or
// a feature of the wrong size.
absl::StatusOr<std::vector<float>> BaselineRecordVector(
    std::string_view name, std::span<const float> feature);

// The baseline's distance between two of its features (see the table).
// InvalidArgumentError for an unknown name or a feature of the wrong size.
absl::StatusOr<double> BaselineDistance(std::string_view name,
                                        std::span<const float> a,
                                        std::span<const float> b);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_BASELINE_H_
