// What several commands share: the service clients.
#ifndef RADISH_CLIENTS_RADISH_CLI_COMMON_H_
#define RADISH_CLIENTS_RADISH_CLI_COMMON_H_

#include <chrono>

#include "absl/status/statusor.h"
#include "clients/radish/extractor_client.h"
#include "clients/radish/index_client.h"
#include "clients/radish/options.h"
#include "clients/radish/profile.h"
#include "radish/v1/descriptor.pb.h"

namespace radish::cli {

// Clients of the services in `options`; the extractor client asks for the
// chosen descriptor kind.
ExtractorClient MakeExtractorClient(const CommonOptions& options,
                                    const ChosenProfile& chosen);
IndexClient MakeIndexClient(const ServiceOptions& options);

// The per-call deadline, deadline_s.
std::chrono::milliseconds CallDeadline(const ServiceOptions& options);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_CLI_COMMON_H_
