// The index's profile (index/index_profile.h) in terms of the descriptor
// library's named profiles (record/profile.h) and the radish.v1 messages:
// the library knows a profile by its records' identity; the clients need to
// know what to describe with.
#ifndef RADISH_SERVICES_INDEX_RECORD_PROFILE_H_
#define RADISH_SERVICES_INDEX_RECORD_PROFILE_H_

#include <optional>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/descriptor_record.h"
#include "index/index_profile.h"
#include "radish/v1/index.pb.h"

namespace radish {

// The named profile `name` (radish-index --profile) as an index profile;
// InvalidArgument naming the known ones.
absl::StatusOr<index::IndexProfile> IndexProfileNamed(absl::string_view name);

// For IndexOptions::profile_of_records: the named profile whose records have
// `identity`, else "custom" with spec's plain ranking (w 0.5, no context).
std::optional<index::IndexProfile> RecordProfile(
    const index::DescriptorIdentity& identity);

// With descriptor_kind and the DescribeRequest params that describe the
// profile's records (parsed from its key).
void IndexProfileToProto(const index::IndexProfile& profile,
                         v1::IndexProfile* proto);

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_RECORD_PROFILE_H_
