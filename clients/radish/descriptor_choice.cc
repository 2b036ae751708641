#include "clients/radish/descriptor_choice.h"

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/record/profile.h"

namespace radish::cli {
namespace {

constexpr char kHybridVersionPrefix[] = "radish-rd/";

}  // namespace

absl::StatusOr<DescriptorChoice> DescriptorNamed(const std::string& name) {
  DescriptorChoice c;
  c.name = name;
  if (c.name.empty()) {
    return absl::InvalidArgumentError(
        "--descriptor is empty; give hybrid, global, local or a baseline "
        "(d2, shell, sector, spider)");
  }
  for (char ch : c.name) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(ch)) && ch != '_' &&
        ch != '-') {
      return absl::InvalidArgumentError(
          absl::StrCat("--descriptor '", c.name, "' is not a descriptor name"));
    }
  }
  if (c.name == "global") {
    c.component = v1::COMPONENT_GLOBAL;
  } else if (c.name == "local") {
    c.component = v1::COMPONENT_LOCAL;
  } else if (c.name != "hybrid") {
    c.kind = c.name;
  }
  return c;
}

absl::Status CheckIndexHolds(const DescriptorChoice& choice,
                             const v1::StatsResponse& stats) {
  if (stats.count() == 0) return absl::OkStatus();
  const std::string& version = stats.descriptor_version();
  const bool fits = choice.one_component()
                        ? version.rfind("radish-" + choice.kind + "/", 0) == 0
                        : absl::StartsWith(version, kHybridVersionPrefix);
  if (fits) return absl::OkStatus();
  const std::string held = DescriptorKindOfVersion(version);
  std::string hint;
  if (!held.empty()) {
    hint = absl::StrCat("; use --descriptor ", held,
                        held == "hybrid" ? " (or global, local)" : "",
                        " for it, or point --index at an index ingested with "
                        "--descriptor ",
                        choice.kind);
  }
  return absl::FailedPreconditionError(absl::StrCat(
      "--descriptor ", choice.name, " needs an index of ",
      choice.one_component() ? "radish-" + choice.kind + "/..."
                             : std::string(kHybridVersionPrefix) + "...",
      " descriptors, but the index holds ", stats.count(), " of ", version,
      " [", stats.params_key(), "]", hint));
}

}  // namespace radish::cli
