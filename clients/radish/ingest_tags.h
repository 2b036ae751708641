// What `radish ingest` stores with each item besides its descriptor
// (docs/operations.md "Payloads"): its path, format and size, and the
// user's tags, from --tag key=value (every item) and --tags FILE (per id,
// a CSV with a header `id,key...` or a JSON object {"id": {"key": "value"}}).
// Search filters on any of them but the path.
#ifndef RADISH_CLIENTS_RADISH_INGEST_TAGS_H_
#define RADISH_CLIENTS_RADISH_INGEST_TAGS_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "clients/radish/ingest_report.h"

namespace radish::cli {

using Tags = std::map<std::string, std::string>;

// "key=value" flags as tags; InvalidArgument naming a malformed one or a
// reserved key (path, format, bytes).
absl::StatusOr<Tags> ParseTagFlags(const std::vector<std::string>& flags);

// The tags of each id in a .csv or .json sidecar; InvalidArgument naming
// the file and line for anything else.
absl::StatusOr<std::map<std::string, Tags>> ReadTagsFile(
    const std::string& path);

// Sets each item's metadata: format (the extension, lower case), bytes (the
// file's size), then `common`, then the item's own tags from `by_id`.
void AttachPayloads(const Tags& common,
                    const std::map<std::string, Tags>& by_id,
                    std::vector<IngestItem>* items);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_INGEST_TAGS_H_
