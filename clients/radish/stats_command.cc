// radish stats [--json]: what radish-index holds (spec §3).
//
// Exit status: 0 done; 1 the index could not be reached; 2 bad usage.
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/json_line.h"

namespace radish::cli {
namespace {

// How far the radii lag the stored set, or nothing when they do not.
std::string ContextLag(const v1::StatsResponse& st) {
  std::string lag;
  if (st.context_pending_writes() > 0) {
    absl::StrAppend(&lag, ", ", st.context_pending_writes(),
                    " writes to reflect");
  }
  if (st.context_recomputing()) absl::StrAppend(&lag, ", recomputing whole");
  if (st.context_normalisers_differ()) {
    absl::StrAppend(&lag, ", measured under older normalisers");
  }
  if (st.context_recomputations() > 0) {
    absl::StrAppend(&lag, absl::StrFormat(" (last whole recomputation %.1f s)",
                                          st.context_last_recompute_seconds()));
  }
  return lag;
}

}  // namespace

int RunStats(const CommonOptions& options, const Args& args,
             const CommandIo& io) {
  if (!args.empty()) {
    return Fail(io, "stats",
                absl::StrCat("unexpected argument '", args[0],
                             "'\nusage: radish stats [--json]"),
                2);
  }
  IndexClient index = MakeIndexClient(options.services);
  absl::StatusOr<v1::StatsResponse> st = index.Stats();
  if (!st.ok()) return Fail(io, "stats", std::string(st.status().message()), 1);
  if (options.json) {
    Json stats = {
        {"count", st->count()},
        {"descriptor_version", st->descriptor_version()},
        {"params", st->params_key()},
        {"max_global", st->max_global()},
        {"max_local", st->max_local()},
        {"normalisers_approximate", st->normalisers_approximate()},
        {"normalisers_stale", st->normalisers_stale()},
        {"prefilter", st->prefilter()},
        {"prefilter_items", st->prefilter_items()},
        {"pending_items", st->pending_items()},
        {"max_k", st->max_k()},
        {"memory_bytes", st->memory_bytes()},
        {"log_bytes", st->log_bytes()},
        {"snapshot_bytes", st->snapshot_bytes()},
        {"data_dir", st->data_dir()},
        {"recovery", st->recovery()},
        {"context_radii", st->context_radii()},
        {"context_pending_writes", st->context_pending_writes()},
        {"context_recomputing", st->context_recomputing()},
        {"context_normalisers_differ", st->context_normalisers_differ()},
        {"context_recomputations", st->context_recomputations()},
        {"context_last_recompute_seconds",
         st->context_last_recompute_seconds()},
        {"address", index.address()}};
    if (st->has_profile()) {
      const v1::IndexProfile& p = st->profile();
      stats["profile"] = {{"name", p.name()},
                          {"descriptor_kind", p.descriptor_kind()},
                          {"weight_local", p.weight_local()},
                          {"context_k", p.context_k()}};
    }
    io.out << JsonLine(stats) << "\n";
    return 0;
  }
  std::ostream& out = io.out;
  out << "radish-index at " << index.address() << "\n";
  out << absl::StrFormat("  models       %lu\n", st->count());
  if (st->has_profile()) {
    const v1::IndexProfile& p = st->profile();
    out << absl::StrFormat(
        "  profile      %s (w %g, %s)\n", p.name(), p.weight_local(),
        p.context_k() > 0 ? absl::StrCat("contextual k ", p.context_k())
                          : std::string("no contextual ranking"));
  } else {
    out << "  profile      none yet (the first records give it one)\n";
  }
  if (!st->descriptor_version().empty()) {
    out << absl::StrFormat("  descriptor   %s (%s)\n", st->descriptor_version(),
                           st->params_key());
  }
  out << absl::StrFormat(
      "  normalisers  M_g %.6g  M_l %.6g%s%s\n", st->max_global(),
      st->max_local(), st->normalisers_approximate() ? "  (approximate)" : "",
      st->normalisers_stale() ? "  (stale after deletes)" : "");
  out << absl::StrFormat("  pre-filter   %s (%lu items built, %lu pending)\n",
                         st->prefilter(), st->prefilter_items(),
                         st->pending_items());
  out << absl::StrFormat("  context      %lu radii cached%s\n",
                         st->context_radii(), ContextLag(*st));
  out << absl::StrFormat("  max k        %u\n", st->max_k());
  out << absl::StrFormat("  memory       %.1f MiB\n",
                         st->memory_bytes() / 1048576.0);
  out << absl::StrFormat(
      "  data         %s (log %.1f MiB, snapshot %.1f MiB)\n", st->data_dir(),
      st->log_bytes() / 1048576.0, st->snapshot_bytes() / 1048576.0);
  if (!st->recovery().empty())
    out << absl::StrFormat("  recovery     %s\n", st->recovery());
  return 0;
}

}  // namespace radish::cli
