// Flags shared by several subcommands.
#ifndef RADISH_CLIENTS_RADISH_COMMON_FLAGS_H_
#define RADISH_CLIENTS_RADISH_COMMON_FLAGS_H_

#include <chrono>
#include <string>

#include "absl/flags/declare.h"
#include "absl/status/statusor.h"
#include "clients/radish/extractor_client.h"
#include "clients/radish/index_client.h"
#include "radish/v1/descriptor.pb.h"

ABSL_DECLARE_FLAG(std::string, extractor);
ABSL_DECLARE_FLAG(std::string, index);
ABSL_DECLARE_FLAG(bool, json);
ABSL_DECLARE_FLAG(int, deadline_s);
ABSL_DECLARE_FLAG(std::string, out);

namespace radish::cli {

// Descriptor parameters from --profile (profile.h) and, overriding it,
// --align, --frames, --width, --grid, --offset and --values; what
// neither sets stays 0 / empty so the server's defaults apply. With a
// baseline --descriptor (descriptor_flag.h): --align alone, and
// InvalidArgument when one of the others is given.
absl::StatusOr<v1::DescriptorParams> ParamsFromFlags();

// Clients with the address flags and what LoadChannelSecurityFlags() read;
// the extractor client asks for the --descriptor kind.
ExtractorClient MakeExtractorClient();
IndexClient MakeIndexClient();

// Reads --tls_ca, --tls_cert, --tls_key, --tls_server_name and the token
// (--token_file, else the RADISH_TOKEN environment variable) once, for every
// client Make*Client returns. Call in main() after parsing the flags; the
// error names the flag and file.
absl::Status LoadChannelSecurityFlags();

// The per-call deadline, --deadline_s.
std::chrono::milliseconds CallDeadline();

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_COMMON_FLAGS_H_
