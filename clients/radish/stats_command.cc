// radish stats [--json]: what radish-index holds (SPEC §3).
//
// Exit status: 0 done; 1 the index could not be reached; 2 bad usage.
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/command.h"
#include "clients/radish/common_flags.h"
#include "clients/radish/eval/results_json.h"

namespace radish::cli {

int RunStats(const Args& args) {
  if (!args.empty()) {
    return Fail("stats",
                absl::StrCat("unexpected argument '", args[0],
                             "'\nusage: radish stats [--json]"),
                2);
  }
  IndexClient index = MakeIndexClient();
  absl::StatusOr<v1::StatsResponse> st = index.Stats();
  if (!st.ok()) return Fail("stats", std::string(st.status().message()), 1);
  const auto b = [](bool v) { return v ? "true" : "false"; };
  if (absl::GetFlag(FLAGS_json)) {
    std::printf(
        "%s\n",
        absl::StrFormat(
            "{\"count\": %u, \"descriptor_version\": %s, \"params\": %s, "
            "\"max_global\": %.17g, \"max_local\": %.17g, "
            "\"normalisers_approximate\": %s, \"normalisers_stale\": %s, "
            "\"prefilter\": %s, \"prefilter_items\": %u, "
            "\"pending_items\": %u, \"max_k\": %u, \"memory_bytes\": %u, "
            "\"log_bytes\": %u, \"snapshot_bytes\": %u, \"data_dir\": %s, "
            "\"recovery\": %s, \"context_radii\": %u, \"address\": %s}",
            st->count(), eval::JsonQuote(st->descriptor_version()),
            eval::JsonQuote(st->params_key()), st->max_global(),
            st->max_local(), b(st->normalisers_approximate()),
            b(st->normalisers_stale()), eval::JsonQuote(st->prefilter()),
            st->prefilter_items(), st->pending_items(), st->max_k(),
            st->memory_bytes(), st->log_bytes(), st->snapshot_bytes(),
            eval::JsonQuote(st->data_dir()), eval::JsonQuote(st->recovery()),
            st->context_radii(), eval::JsonQuote(index.address()))
            .c_str());
    return 0;
  }
  std::printf("radish-index at %s\n", index.address().c_str());
  std::printf("  models       %lu\n", static_cast<unsigned long>(st->count()));
  if (!st->descriptor_version().empty()) {
    std::printf("  descriptor   %s (%s)\n", st->descriptor_version().c_str(),
                st->params_key().c_str());
  }
  std::printf("  normalisers  M_g %.6g  M_l %.6g%s%s\n", st->max_global(),
              st->max_local(),
              st->normalisers_approximate() ? "  (approximate)" : "",
              st->normalisers_stale() ? "  (stale after deletes)" : "");
  std::printf("  pre-filter   %s (%lu items built, %lu pending)\n",
              st->prefilter().c_str(),
              static_cast<unsigned long>(st->prefilter_items()),
              static_cast<unsigned long>(st->pending_items()));
  std::printf("  context      %lu radii cached\n",
              static_cast<unsigned long>(st->context_radii()));
  std::printf("  max k        %u\n", st->max_k());
  std::printf("  memory       %.1f MiB\n", st->memory_bytes() / 1048576.0);
  std::printf("  data         %s (log %.1f MiB, snapshot %.1f MiB)\n",
              st->data_dir().c_str(), st->log_bytes() / 1048576.0,
              st->snapshot_bytes() / 1048576.0);
  if (!st->recovery().empty())
    std::printf("  recovery     %s\n", st->recovery().c_str());
  return 0;
}

}  // namespace radish::cli
