// The configurations `--profile` names (docs/retrieval.md "Defaults"):
//   radish  the measured default (docs/retrieval.md): align cpca, 26 views,
//           a cube-map G with 3 x 3 cells a face plus rotation-invariant
//           harmonic shell energies (16 x 16, scale 4), square-rooted values,
//           local grid N = 2, gray offset o = 0.25, compared by the minimum
//           over the 48 cube poses; search with local weight w = 0.6 and
//           contextual ranking over k = 20 neighbours.
//   paper   the paper-exact configuration of spec §1: the servers' own
//           defaults (align none, N = 3, o = 0, raw values), w = 0.5, no
//           contextual ranking.
// A flag given on the command line (--grid, --frames, --values,
// --weight_local, ...) overrides its profile's value.
#ifndef RADISH_CLIENTS_RADISH_PROFILE_H_
#define RADISH_CLIENTS_RADISH_PROFILE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "clients/radish/options.h"
#include "index/error_reason.h"
#include "radish/v1/descriptor.pb.h"
#include "radish/v1/index.pb.h"

namespace radish::cli {

struct Profile {
  std::string name;
  // Descriptor parameters; 0 / empty leave the server's default.
  std::vector<v1::Alignment> frames;
  bool sqrt_values = false;
  uint32_t grid = 0;
  double gray_offset = 0;
  uint32_t views = 0;
  uint32_t cube_cells = 0;
  uint32_t harmonic_shells = 0;
  uint32_t harmonic_bands = 0;
  double harmonic_scale = 0;
  uint32_t pose_group = 0;
  // Search; 0 weight leaves the index's default (0.5).
  double weight_local = 0;
  uint32_t context_k = 0;
};

// The profile called `name`; InvalidArgument naming the known ones.
absl::StatusOr<Profile> ProfileNamed(absl::string_view name);

// Sets SearchRequest.weight_local and context_k from options.weight_local
// and context_k where given, else from options.profile. With a baseline
// descriptor, or a request for the global or local component, no weight is
// set (InvalidArgument for --weight_local); a component also drops the
// profile's context_k (contextual ranking is the hybrid ranking's). Call
// after setting request->component().
absl::Status SetRanking(const ProfileOptions& options,
                        v1::SearchRequest* request);

// What to do about a refusal by radish-index whose reason
// (ErrorReasonOf, services/common/status_to_grpc.h) is `reason`, one line
// starting "hint: "; empty unless the index refused a descriptor identity
// (version, parameters, metric) other than the one it is locked to.
std::string IdentityMismatchHint(index::ErrorReason reason);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_PROFILE_H_
