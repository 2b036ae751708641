// Profiles: the named configurations radish ships (docs/retrieval.md
// "Defaults"), each the descriptor parameters to describe with and the
// ranking a search uses unless asked otherwise.
//   radish  the measured default: align cpca, 26 views, a cube-map G with
//           3 x 3 cells a face plus rotation-invariant harmonic shell
//           energies (16 x 16, scale 4), square-rooted values, local grid
//           N = 2, gray offset o = 0.25, compared by the minimum over the 48
//           cube poses; local weight w = 0.6 and contextual ranking over
//           k = 20 neighbours.
//   paper   spec §1's paper-exact configuration: DescriptorParams' own
//           defaults (align none, N = 3, o = 0, raw values, 13 views),
//           w = 0.5, no contextual ranking.
// The servers describe with kDefaultProfile's parameters where a request
// leaves them unset; an index reports the profile it was created with, and
// the clients use it unless told otherwise.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_PROFILE_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_PROFILE_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/extractor/descriptor/record/descriptor.h"

namespace radish {

inline constexpr char kDefaultProfile[] = "radish";
// What an index reports whose records match no named profile.
inline constexpr char kCustomProfile[] = "custom";

// How a search ranks unless its request says otherwise.
struct Ranking {
  // The local share w of the hybrid distance, in (0, 1]; 0.5 is spec's
  // unweighted d_g / M_g + d_l / M_l.
  double weight_local = 0.5;
  // Contextual ranking over this many neighbours; 0: off (spec's plain d).
  int context_k = 0;

  bool operator==(const Ranking&) const = default;
};

struct Profile {
  std::string name;
  DescriptorParams params;
  Ranking ranking;
};

// The profiles radish ships, kDefaultProfile first.
std::vector<Profile> NamedProfiles();

// The profile called `name`; InvalidArgumentError naming the known ones.
absl::StatusOr<Profile> ProfileNamed(absl::string_view name);

// The descriptor kind of records of `version` as DescribeRequest names it:
// "hybrid" for radish-rd/N, "d2" for "radish-d2/1"; "" for any other form.
std::string DescriptorKindOfVersion(absl::string_view version);

// The named profile whose hybrid records have the identity `version` /
// `params_key` (what an index is locked to); nullopt when none has.
std::optional<Profile> ProfileOfRecords(absl::string_view version,
                                        absl::string_view params_key);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_PROFILE_H_
