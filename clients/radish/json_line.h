// The one JSON writer of the CLI: every --json line (ingest, describe, stats,
// query, delete, eval) and eval's results files. Values are nlohmann-json
// documents with their members in the order they were set; JsonLine() writes
// one on one line with ", " between members and ": " after keys, the layout
// radish has always printed (and scripts grep).
#ifndef RADISH_CLIENTS_RADISH_JSON_LINE_H_
#define RADISH_CLIENTS_RADISH_JSON_LINE_H_

#include <string>

#include "nlohmann/json.hpp"

namespace radish::cli {

using Json = nlohmann::ordered_json;

// `value` on one line, without a trailing newline. Strings are escaped by
// nlohmann-json (quotes, backslashes, control characters; bytes that are not
// UTF-8 become U+FFFD); integers print as they are, floating values in their
// shortest round-trip form and non-finite ones as null.
std::string JsonLine(const Json& value);

// The double that `v`'s shortest decimal form spells, for float data such as
// descriptor values: JsonLine prints it as 0.1 rather than the float's exact
// double, 0.10000000149011612.
double ShortestDouble(float v);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_JSON_LINE_H_
