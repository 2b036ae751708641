// The CLI's flags as the commands' options (options.h). Only main.cc reads
// flags, through these; the commands never do.
#ifndef RADISH_CLIENTS_RADISH_CLI_FLAGS_H_
#define RADISH_CLIENTS_RADISH_CLI_FLAGS_H_

#include "absl/status/status.h"
#include "clients/radish/options.h"

namespace radish::cli {

// Reads --tls_ca, --tls_cert, --tls_key, --tls_server_name and the token
// (--token_file, else the RADISH_TOKEN environment variable) once, for the
// options below. Call after parsing the flags; the error names the flag and
// file.
absl::Status LoadChannelSecurityFlags();

CommonOptions CommonOptionsFromFlags();
// With catch_sigint set: the command line's ingest stops at Ctrl-C.
IngestOptions IngestOptionsFromFlags();
QueryOptions QueryOptionsFromFlags();
EvalOptions EvalOptionsFromFlags();
ListOptions ListOptionsFromFlags();
RenderOptions RenderOptionsFromFlags();
ImportOptions ImportOptionsFromFlags();

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_CLI_FLAGS_H_
