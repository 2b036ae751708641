#include "services/index/record_profile.h"

#include <string>
#include <string_view>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "services/common/descriptor_convert.h"
#include "services/extractor/descriptor/record/alignment.h"
#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/record/profile.h"

namespace radish {
namespace {

index::IndexProfile FromNamed(const Profile& p) {
  return {.name = p.name,
          .version = kDescriptorVersion,
          .params = ParamsKey(p.params),
          .weight_local = p.ranking.weight_local,
          .context_k = p.ranking.context_k};
}

}  // namespace

absl::StatusOr<index::IndexProfile> IndexProfileNamed(absl::string_view name) {
  absl::StatusOr<Profile> p = ProfileNamed(name);
  if (!p.ok()) return p.status();
  return FromNamed(*p);
}

std::optional<index::IndexProfile> RecordProfile(
    const index::DescriptorIdentity& identity) {
  if (std::optional<Profile> p =
          ProfileOfRecords(identity.version, identity.params)) {
    return FromNamed(*p);
  }
  return index::IndexProfile{.name = kCustomProfile,
                             .version = identity.version,
                             .params = identity.params};
}

void IndexProfileToProto(const index::IndexProfile& profile,
                         v1::IndexProfile* proto) {
  proto->set_name(profile.name);
  proto->set_descriptor_version(profile.version);
  proto->set_params_key(profile.params);
  proto->set_descriptor_kind(DescriptorKindOfVersion(profile.version));
  proto->set_weight_local(profile.weight_local);
  proto->set_context_k(static_cast<uint32_t>(profile.context_k));
  if (profile.version == kDescriptorVersion) {
    // A key this build cannot parse leaves params unset.
    absl::StatusOr<DescriptorParams> p = ParseParamsKey(profile.params);
    if (p.ok()) ParamsToProto(*p, proto->mutable_params());
    return;
  }
  // A baseline's key ends ",align=A" when its feature depends on the pose.
  for (absl::string_view part : absl::StrSplit(profile.params, ',')) {
    if (!absl::ConsumePrefix(&part, "align=")) continue;
    Alignment a;
    if (ParseAlignment(std::string_view(part.data(), part.size()), &a)) {
      v1::DescriptorParams align_only;
      DescriptorParams with_align;
      with_align.align = a;
      ParamsToProto(with_align, &align_only);
      proto->mutable_params()->set_align(align_only.align());
    }
  }
}

}  // namespace radish
