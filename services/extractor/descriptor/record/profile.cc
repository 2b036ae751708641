#include "services/extractor/descriptor/record/profile.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"

namespace radish {
namespace {

Profile RadishProfile() {
  Profile p;
  p.name = kDefaultProfile;
  DescriptorParams& d = p.params;
  d.align = Alignment::kCpca;
  d.sqrt_values = true;
  d.grid = 2;
  d.gray_offset = 0.25;
  d.views = 26;
  d.cube_cells = 3;
  d.harmonic_shells = 16;
  d.harmonic_bands = 16;
  d.harmonic_scale = 4;
  d.pose_group = 48;
  p.ranking = {.weight_local = 0.6, .context_k = 20};
  return p;
}

Profile PaperProfile() {
  Profile p;
  p.name = "paper";
  return p;
}

}  // namespace

std::vector<Profile> NamedProfiles() {
  return {RadishProfile(), PaperProfile()};
}

absl::StatusOr<Profile> ProfileNamed(absl::string_view name) {
  std::vector<std::string> names;
  for (Profile& p : NamedProfiles()) {
    if (p.name == name) return p;
    names.push_back(p.name);
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "unknown profile '", name, "'; the profiles are ",
      absl::StrJoin(names, ", "), " (", kDefaultProfile, " is the default)"));
}

std::string DescriptorKindOfVersion(absl::string_view version) {
  if (!absl::ConsumePrefix(&version, "radish-")) return "";
  const size_t slash = version.find('/');
  if (slash == absl::string_view::npos) return "";
  const absl::string_view kind = version.substr(0, slash);
  return kind == "rd" ? "hybrid" : std::string(kind);
}

std::optional<Profile> ProfileOfRecords(absl::string_view version,
                                        absl::string_view params_key) {
  if (version != kDescriptorVersion) return std::nullopt;
  for (Profile& p : NamedProfiles()) {
    if (ParamsKey(p.params) == params_key) return p;
  }
  return std::nullopt;
}

}  // namespace radish
