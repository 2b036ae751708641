#include "services/extractor/descriptor/descriptor_kind.h"

#include <chrono>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/baselines/baseline.h"

namespace radish {

const DescriptorKind& HybridDescriptorKind();  // hybrid_kind.cc

namespace {

// Any baseline (baselines/baseline.h) as a one-component kind: G is
// BaselineRecordVector of DescribeBaseline's feature (the feature itself for
// D2, z = Lᵀx for the shape histograms) and the record's metric is the
// spec's, so the index ranks by the baseline's own distance.
class BaselineKind final : public DescriptorKind {
 public:
  explicit BaselineKind(const BaselineSpec& spec) : spec_(spec) {}

  std::string_view name() const override { return spec_.name; }
  std::string_view version() const override { return spec_.version; }
  std::string_view reads() const override {
    return spec_.pose_dependent ? "align" : "none";
  }
  bool has_local() const override { return false; }
  bool supports_poses() const override { return false; }

  absl::StatusOr<Descriptor> Describe(Describer& /*describer*/, Mesh mesh,
                                      const DescriptorParams& params,
                                      StageTimes* times) const override {
    const auto start = std::chrono::steady_clock::now();
    BaselineOptions options;
    options.align = params.align;
    Descriptor d;
    absl::StatusOr<std::vector<float>> feature =
        DescribeBaseline(spec_.name, std::move(mesh), options, &d.facts);
    if (!feature.ok()) return feature.status();
    d.version = std::string(spec_.version);
    d.params = DescriptorParams{};
    // Only the alignment means anything to a baseline.
    d.params.align = spec_.pose_dependent ? params.align : Alignment::kNone;
    d.params_key = BaselineParamsKey(spec_, d.params.align);
    absl::StatusOr<std::vector<float>> stored =
        BaselineRecordVector(spec_.name, *feature);
    if (!stored.ok()) return stored.status();
    d.global = *std::move(stored);
    d.metric = spec_.metric;
    // The whole feature is the "global" stage: the one stage a baseline has.
    if (times != nullptr) {
      times->global_ms += std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - start)
                              .count();
    }
    return d;
  }

 private:
  const BaselineSpec& spec_;
};

std::vector<const DescriptorKind*> BuildKinds() {
  // The kinds that are not baselines, first: one line per kind file.
  std::vector<const DescriptorKind*> kinds = {
      &HybridDescriptorKind(),
  };
  for (const BaselineSpec& spec : Baselines()) {
    kinds.push_back(new BaselineKind(spec));  // lives as long as the process
  }
  return kinds;
}

}  // namespace

std::span<const DescriptorKind* const> DescriptorKinds() {
  static const std::vector<const DescriptorKind*>* const kKinds =
      new std::vector<const DescriptorKind*>(BuildKinds());
  return *kKinds;
}

const DescriptorKind* FindDescriptorKind(std::string_view name) {
  if (name.empty()) name = kHybridKindName;
  for (const DescriptorKind* k : DescriptorKinds()) {
    if (k->name() == name) return k;
  }
  return nullptr;
}

absl::StatusOr<const DescriptorKind*> DescriptorKindNamed(
    std::string_view name) {
  const DescriptorKind* k = FindDescriptorKind(name);
  if (k == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown descriptor \"", std::string(name),
                     "\"; the known ones are ", DescriptorKindNames()));
  }
  return k;
}

std::string DescriptorKindNames() {
  std::string out;
  for (const DescriptorKind* k : DescriptorKinds()) {
    absl::StrAppend(&out, out.empty() ? "" : ", ", std::string(k->name()));
  }
  return out;
}

}  // namespace radish
