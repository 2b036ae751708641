// --descriptor (ProfileOptions::descriptor): which descriptor ingest, query and
// describe ask the extractor for, and what eval ranks by (docs/baselines.md).
//   hybrid   spec's global + local descriptor (the default)
//   global   eval: the hybrid index ranked by its G component alone
//   local    eval: ... by its L component alone
//   d2, shell, sector, spider, ...  a baseline, in an index of its own
// For ingest, query and describe, global and local are the hybrid (query
// picks a component with --component). The CLI does not know the baselines
// itself: the extractor names the known ones for a name it does not know.
#ifndef RADISH_CLIENTS_RADISH_DESCRIPTOR_CHOICE_H_
#define RADISH_CLIENTS_RADISH_DESCRIPTOR_CHOICE_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "radish/v1/index.pb.h"

namespace radish::cli {

struct DescriptorChoice {
  std::string name;  // as given
  // DescribeRequest.descriptor_kind: "hybrid", or the baseline's name.
  std::string kind = "hybrid";
  v1::Component component = v1::COMPONENT_HYBRID;  // what eval ranks by

  // A baseline: G only, no hybrid parameters, no local share to weigh.
  bool one_component() const { return kind != "hybrid"; }
};

// The choice `name` (--descriptor) stands for; InvalidArgument for an empty
// or malformed name.
absl::StatusOr<DescriptorChoice> DescriptorNamed(const std::string& name);

// Checks that an index whose Stats are `stats` holds `choice`'s descriptors:
// radish-rd/... for hybrid, global and local, radish-<name>/... for a
// baseline. FailedPrecondition naming what the index holds and the
// --descriptor that fits it. An empty index passes.
absl::Status CheckIndexHolds(const DescriptorChoice& choice,
                             const v1::StatsResponse& stats);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_DESCRIPTOR_CHOICE_H_
