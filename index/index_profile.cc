#include "index/index_profile.h"

#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "index/error_reason.h"

namespace radish::index {
namespace {

// One field a line after the format's tag; %.17g keeps w exact.
constexpr absl::string_view kFormatTag = "radish-index-profile/1";

}  // namespace

std::string IndexProfile::ToString() const {
  std::string out =
      absl::StrCat(name, ": ", version, " [", params, "], w ", weight_local);
  if (context_k > 0) {
    absl::StrAppend(&out, ", context k ", context_k);
  } else {
    absl::StrAppend(&out, ", no contextual ranking");
  }
  return out;
}

absl::Status CheckProfileTakes(const IndexProfile& profile,
                               const DescriptorRecord& record) {
  if (profile.Takes(record.descriptor)) return absl::OkStatus();
  return WithErrorReason(
      ErrorReason::kIdentityMismatch,
      absl::FailedPreconditionError(absl::StrCat(
          "item ", QuoteId(record.id), " has descriptor ",
          record.descriptor.version, " [", record.descriptor.params,
          "] but this index's profile is ", profile.ToString(),
          "; describe with the index's profile (the clients' default)")));
}

absl::Status ValidateProfile(const IndexProfile& p) {
  for (const std::string* field : {&p.name, &p.version, &p.params}) {
    if (field->empty() || field->find('\n') != std::string::npos) {
      return absl::InvalidArgumentError(absl::StrCat(
          "an index profile needs a name, a descriptor version and a "
          "parameter key, each one line; got '",
          p.name, "', '", p.version, "', '", p.params, "'"));
    }
  }
  if (!(p.weight_local > 0 && p.weight_local <= 1)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "a profile's weight_local must be in (0, 1], not ", p.weight_local));
  }
  if (p.context_k < 0 || p.context_k > 1000) {
    return absl::InvalidArgumentError(absl::StrCat(
        "a profile's context_k must be in [0, 1000], not ", p.context_k));
  }
  return absl::OkStatus();
}

std::string EncodeProfile(const IndexProfile& p) {
  return absl::StrFormat("%s\n%s\n%s\n%s\n%.17g\n%d", kFormatTag, p.name,
                         p.version, p.params, p.weight_local, p.context_k);
}

absl::StatusOr<IndexProfile> DecodeProfile(absl::string_view text) {
  const std::vector<absl::string_view> lines = absl::StrSplit(text, '\n');
  IndexProfile p;
  if (lines.size() != 6 || lines[0] != kFormatTag ||
      !absl::SimpleAtod(lines[4], &p.weight_local) ||
      !absl::SimpleAtoi(lines[5], &p.context_k)) {
    return absl::DataLossError(
        "the index's stored profile is unreadable (not written by this "
        "version of radish-index?)");
  }
  p.name = std::string(lines[1]);
  p.version = std::string(lines[2]);
  p.params = std::string(lines[3]);
  if (absl::Status s = ValidateProfile(p); !s.ok()) {
    return absl::DataLossError(
        absl::StrCat("the index's stored profile is invalid: ", s.message()));
  }
  return p;
}

}  // namespace radish::index
