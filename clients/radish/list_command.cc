// radish list [--after ID] [--limit N]: the stored ids and their payloads
// (metadata and mesh facts), in id order, a page of radish-index's List at a
// time.
//
// Exit status: 0 done; 1 the index failed; 2 bad usage.
#include <algorithm>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/json_line.h"

namespace radish::cli {

int RunList(const ListOptions& options, const Args& args, const CommandIo& io) {
  if (!args.empty()) {
    return Fail(io, "list",
                absl::StrCat("unexpected argument '", args[0],
                             "'\nusage: radish list [--after ID] [--limit N] "
                             "[--json]"),
                2);
  }
  if (options.limit < 0) return Fail(io, "list", "--limit must be >= 0", 2);
  const bool json = options.common.json;
  IndexClient index = MakeIndexClient(options.common.services);
  std::string after = options.after;
  int printed = 0;
  while (options.limit == 0 || printed < options.limit) {
    const uint32_t want =
        options.limit == 0
            ? 1000
            : static_cast<uint32_t>(std::min(options.limit - printed, 1000));
    absl::StatusOr<v1::ListResponse> page =
        index.List(after, want, /*with_descriptors=*/false);
    if (!page.ok()) {
      return Fail(io, "list", std::string(page.status().message()), 1);
    }
    for (const v1::GetResponse& item : page->items()) {
      // Sorted: a protobuf map has no order of its own.
      const std::map<std::string, std::string> sorted(item.metadata().begin(),
                                                      item.metadata().end());
      Json metadata = Json::object();
      for (const auto& [k, v] : sorted) metadata[k] = v;
      if (json) {
        io.out << JsonLine({{"id", item.id()},
                            {"metadata", metadata},
                            {"triangles", item.record().facts().triangles()}})
               << "\n";
      } else {
        std::string line = item.id();
        for (const auto& [k, v] : metadata.items()) {
          absl::StrAppend(&line, "  ", k, "=", v.get<std::string>());
        }
        io.out << line << "\n";
      }
      ++printed;
      after = item.id();
    }
    if (page->next_after().empty()) return 0;
    after = page->next_after();
  }
  // Cut by --limit with more stored: say where to go on.
  if (json) {
    io.out << JsonLine({{"next_after", after}}) << "\n";
  } else {
    io.err << "radish list: more after '" << after << "': radish list --after '"
           << after << "'\n";
  }
  return 0;
}

}  // namespace radish::cli
