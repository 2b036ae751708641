// Which configuration a command runs with (docs/retrieval.md "Defaults";
// the profiles themselves are the record library's, record/profile.h):
//   --profile NAME   that profile, when given;
//   otherwise        the profile the index reports (Stats), so that an index
//                    is described and searched as it was filled;
//   for an index with none yet (empty), or a command without one,
//                    kDefaultProfile (radish).
// Flags (--grid, --frames, --values, --weight_local, ...) override the
// chosen profile's values; the index refuses records of other parameters.
#ifndef RADISH_CLIENTS_RADISH_PROFILE_H_
#define RADISH_CLIENTS_RADISH_PROFILE_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "clients/radish/descriptor_choice.h"
#include "clients/radish/options.h"
#include "index/error_reason.h"
#include "radish/v1/descriptor.pb.h"
#include "radish/v1/index.pb.h"
#include "services/extractor/descriptor/record/profile.h"

namespace radish::cli {

struct ChosenProfile {
  Profile profile;
  DescriptorChoice descriptor;  // --descriptor, or the index's kind
  // The index's own (not --profile, not the default): searches then leave
  // the ranking to the index, which fills in its profile's.
  bool from_index = false;
};

// The profile and descriptor a command uses, given the index's Stats when
// the command talks to an index (null otherwise). InvalidArgument for an
// unknown --profile or --descriptor name.
absl::StatusOr<ChosenProfile> ChooseProfile(const ProfileOptions& options,
                                            const v1::StatsResponse* stats);

// Usage errors in the profile flags (names, values), found before any
// service is called: ChooseProfile and ParamsFrom without an index.
absl::Status CheckProfileFlags(const ProfileOptions& options);

// The DescribeRequest params: the chosen profile's, every field set, with
// align, frames, width, grid, offset and values from the flags where given.
// With a baseline descriptor (descriptor_choice.h): align alone, and
// InvalidArgument naming the flag when one of the others is given.
absl::StatusOr<v1::DescriptorParams> ParamsFrom(const ProfileOptions& options,
                                                const ChosenProfile& chosen);

// FailedPrecondition, before anything is described, when `params` describe
// records other than those of the index's profile (`stats`), naming both
// and what to do; OK for an index without a profile.
absl::Status CheckIndexTakes(const ChosenProfile& chosen,
                             const v1::DescriptorParams& params,
                             const v1::StatsResponse& stats);

// Sets SearchRequest.weight_local and context_k from options.weight_local
// and context_k where given; else from a profile not the index's (which the
// index applies itself). With a baseline descriptor, or a request for the
// global or local component, no weight is set (InvalidArgument for
// --weight_local) nor the profile's context_k. Call after setting
// request->component().
absl::Status SetRanking(const ProfileOptions& options,
                        const ChosenProfile& chosen,
                        v1::SearchRequest* request);

// One line saying how the results were ranked, and, for contextual ranking,
// what that does to the distances.
std::string DescribeRanking(const v1::Ranking& ranking);

// What to do about a refusal by radish-index whose reason
// (ErrorReasonOf, services/common/status_to_grpc.h) is `reason`, one line
// starting "hint: "; empty unless the index refused a descriptor identity
// (version, parameters, metric) other than the one it is locked to.
std::string IdentityMismatchHint(index::ErrorReason reason);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_PROFILE_H_
