// IndexProfile: the configuration an index keeps with its records, so that
// no client has to repeat it (docs/operations.md "Profiles"): which records
// it takes (descriptor version and parameter key) and how a search ranks
// unless it asks otherwise. Set once: by Index::SetProfile (radish-index
// --profile) or by the first insert (IndexOptions::profile_of_records), and
// durable from then on, in the store's meta entries.
#ifndef RADISH_INDEX_INDEX_PROFILE_H_
#define RADISH_INDEX_INDEX_PROFILE_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/descriptor_record.h"

namespace radish::index {

struct IndexProfile {
  // "radish", "paper" (record/profile.h), or "custom" for records no named
  // profile describes. Names a configuration for people; the records'
  // identity below is what is checked.
  std::string name;
  std::string version;  // e.g. "radish-rd/1"
  std::string params;   // the records' parameter key
  // The ranking a search uses where it leaves these unset: the local share
  // w in (0, 1] and the contextual ranking's k (0: off).
  double weight_local = 0.5;
  int context_k = 0;

  bool operator==(const IndexProfile&) const = default;
  // Whether records of `d`'s version and parameter key are this profile's.
  bool Takes(const Descriptor& d) const {
    return d.version == version && d.params == params;
  }
  // "radish: radish-rd/1 [bin=30,...], w 0.6, context k 20".
  std::string ToString() const;
};

// FailedPrecondition (IDENTITY_MISMATCH) naming the item and the profile
// unless `profile` takes `record` (IndexProfile::Takes).
absl::Status CheckProfileTakes(const IndexProfile& profile,
                               const DescriptorRecord& record);

// InvalidArgumentError for an empty name, version or params, a name or key
// with a line break, w outside (0, 1] or k outside [0, 1000].
absl::Status ValidateProfile(const IndexProfile& profile);

// The meta entry's value and back; Decode refuses (DataLoss) text that
// Encode did not write.
std::string EncodeProfile(const IndexProfile& profile);
absl::StatusOr<IndexProfile> DecodeProfile(absl::string_view text);

}  // namespace radish::index

#endif  // RADISH_INDEX_INDEX_PROFILE_H_
