// The hybrid global + local radial distance descriptor (spec §1) as a
// descriptor kind: Describer::Describe.
#include "services/extractor/descriptor/descriptor_kind.h"

namespace radish {
namespace {

class HybridKind final : public DescriptorKind {
 public:
  std::string_view name() const override { return kHybridKindName; }
  std::string_view version() const override { return kDescriptorVersion; }
  std::string_view reads() const override { return "all"; }
  bool has_local() const override { return true; }
  bool supports_poses() const override { return true; }
  absl::StatusOr<Descriptor> Describe(Describer& describer, Mesh mesh,
                                      const DescriptorParams& params,
                                      StageTimes* times) const override {
    return describer.Describe(std::move(mesh), params, times);
  }
};

}  // namespace

const DescriptorKind& HybridDescriptorKind() {
  static const HybridKind* const kKind = new HybridKind();
  return *kKind;
}

}  // namespace radish
