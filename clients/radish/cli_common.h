// What several commands share: descriptor parameters from the profile
// options, and the service clients.
#ifndef RADISH_CLIENTS_RADISH_CLI_COMMON_H_
#define RADISH_CLIENTS_RADISH_CLI_COMMON_H_

#include <chrono>

#include "absl/status/statusor.h"
#include "clients/radish/extractor_client.h"
#include "clients/radish/index_client.h"
#include "clients/radish/options.h"
#include "radish/v1/descriptor.pb.h"

namespace radish::cli {

// Descriptor parameters from the profile (profile.h) and, overriding it,
// align, frames, width, grid, offset and values; what neither sets stays
// 0 / empty so the server's defaults apply. With a baseline descriptor
// (descriptor_choice.h): align alone, and InvalidArgument naming the flag
// when one of the others is given.
absl::StatusOr<v1::DescriptorParams> ParamsFrom(const ProfileOptions& options);

// Clients of the services in `options`; the extractor client asks for the
// descriptor kind of options.profile.descriptor.
ExtractorClient MakeExtractorClient(const CommonOptions& options);
IndexClient MakeIndexClient(const ServiceOptions& options);

// The per-call deadline, deadline_s.
std::chrono::milliseconds CallDeadline(const ServiceOptions& options);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_CLI_COMMON_H_
