#include "clients/radish/profile.h"

#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "clients/radish/descriptor_choice.h"

namespace radish::cli {

absl::StatusOr<Profile> ProfileNamed(absl::string_view name) {
  Profile p;
  p.name = std::string(name);
  if (name == "radish") {
    p.frames = {v1::ALIGNMENT_CPCA};
    p.sqrt_values = true;
    p.grid = 2;
    p.gray_offset = 0.25;
    p.views = 26;
    p.cube_cells = 3;
    p.harmonic_shells = 16;
    p.harmonic_bands = 16;
    p.harmonic_scale = 4;
    p.pose_group = 48;
    p.weight_local = 0.6;
    p.context_k = 20;
    return p;
  }
  if (name == "paper") return p;
  return absl::InvalidArgumentError(absl::StrCat(
      "--profile must be radish (the default) or paper, not '", name, "'"));
}

absl::Status SetRanking(const ProfileOptions& options,
                        v1::SearchRequest* request) {
  absl::StatusOr<Profile> profile = ProfileNamed(options.profile);
  if (!profile.ok()) return profile.status();
  absl::StatusOr<DescriptorChoice> descriptor =
      DescriptorNamed(options.descriptor);
  if (!descriptor.ok()) return descriptor.status();
  if (descriptor->one_component() ||
      request->component() == v1::COMPONENT_GLOBAL ||
      request->component() == v1::COMPONENT_LOCAL) {
    // Only the hybrid ranking has a local share (and a context): a baseline
    // or one component keeps the profile's context_k (hybrid ranking only)
    // and never its weight.
    if (options.weight_local != 0) {
      return absl::InvalidArgumentError(
          "--weight_local weighs the hybrid's two components; a baseline "
          "descriptor or a single component has one");
    }
    profile->weight_local = 0;
    if (request->component() == v1::COMPONENT_GLOBAL ||
        request->component() == v1::COMPONENT_LOCAL) {
      profile->context_k = 0;
    }
  }
  const double w =
      options.weight_local != 0 ? options.weight_local : profile->weight_local;
  if (!(w >= 0 && w <= 1)) {  // NaN fails too
    return absl::InvalidArgumentError(
        "--weight_local must be in (0, 1] (0: the index's default, 0.5)");
  }
  const int context_k =
      options.context_k.value_or(static_cast<int>(profile->context_k));
  if (context_k < 0) {
    return absl::InvalidArgumentError("--context_k must be >= 0 (0: off)");
  }
  request->set_weight_local(w);
  request->set_context_k(static_cast<uint32_t>(context_k));
  return absl::OkStatus();
}

std::string IdentityMismatchHint(index::ErrorReason reason) {
  if (reason != index::ErrorReason::kIdentityMismatch) return "";
  return "hint: this index was filled with other descriptor parameters. "
         "Use the --profile (and flags) it was ingested with (indexes made "
         "before the profiles existed hold --profile paper descriptors), or "
         "ingest into a fresh --data directory";
}

}  // namespace radish::cli
