// radish delete ID...: removes stored models from radish-index (spec §3).
// All or nothing: an unknown id fails the call and nothing is deleted.
//
// Exit status: 0 done; 1 refused or unreachable; 2 bad usage.
#include <string>

#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/json_line.h"

namespace radish::cli {

int RunDelete(const CommonOptions& options, const Args& ids,
              const CommandIo& io) {
  if (ids.empty()) {
    return Fail(io, "delete",
                "name at least one model id, e.g. radish delete m42", 2);
  }
  IndexClient index = MakeIndexClient(options.services);
  absl::StatusOr<uint64_t> deleted = index.Delete(ids);
  if (!deleted.ok()) {
    return Fail(
        io, "delete",
        std::string(deleted.status().message()) + " (nothing was deleted)", 1);
  }
  if (options.json) {
    io.out << JsonLine(Json{{"deleted", *deleted}}) << "\n";
  } else {
    io.out << "deleted " << *deleted << " model" << (*deleted == 1 ? "" : "s")
           << "\n";
  }
  return 0;
}

}  // namespace radish::cli
