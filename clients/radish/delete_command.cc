// radish delete ID...: removes stored models from radish-index (SPEC §3).
// All or nothing: an unknown id fails the call and nothing is deleted.
//
// Exit status: 0 done; 1 refused or unreachable; 2 bad usage.
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "clients/radish/command.h"
#include "clients/radish/common_flags.h"

namespace radish::cli {

int RunDelete(const Args& ids) {
  if (ids.empty()) {
    return Fail("delete", "name at least one model id, e.g. radish delete m42",
                2);
  }
  IndexClient index = MakeIndexClient();
  absl::StatusOr<uint64_t> deleted = index.Delete(ids);
  if (!deleted.ok()) {
    return Fail(
        "delete",
        std::string(deleted.status().message()) + " (nothing was deleted)", 1);
  }
  if (absl::GetFlag(FLAGS_json)) {
    std::printf("{\"deleted\": %lu}\n", static_cast<unsigned long>(*deleted));
  } else {
    std::printf("deleted %lu model%s\n", static_cast<unsigned long>(*deleted),
                *deleted == 1 ? "" : "s");
  }
  return 0;
}

}  // namespace radish::cli
