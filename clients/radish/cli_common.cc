#include "clients/radish/cli_common.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "absl/strings/str_cat.h"
#include "clients/radish/commands.h"
#include "clients/radish/profile.h"

namespace radish::cli {
namespace {}  // namespace

int Fail(const CommandIo& io, const char* command, const std::string& message,
         int code) {
  io.err << "radish " << command << ": " << message << "\n";
  io.err.flush();
  return code;
}

ExtractorClient MakeExtractorClient(const CommonOptions& options,
                                    const ChosenProfile& chosen) {
  const ServiceOptions& s = options.services;
  ExtractorClient client(s.extractor, CallDeadline(s), s.security);
  client.set_descriptor_kind(chosen.descriptor.kind);
  client.set_max_mesh_bytes(
      static_cast<uint64_t>(std::max<int64_t>(0, s.max_mesh_bytes)));
  return client;
}

IndexClient MakeIndexClient(const ServiceOptions& options) {
  return IndexClient(options.index, CallDeadline(options), options.security);
}

std::chrono::milliseconds CallDeadline(const ServiceOptions& options) {
  return std::chrono::seconds(options.deadline_s);
}

}  // namespace radish::cli
