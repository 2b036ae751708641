// The CLI's help: `radish --help` (the commands, one line each) and
// `radish help CMD` / `radish CMD --help` (that command's flags and
// examples). Flag texts come from the flags themselves (cli_flags.cc), so a
// flag's help is written once.
#ifndef RADISH_CLIENTS_RADISH_HELP_H_
#define RADISH_CLIENTS_RADISH_HELP_H_

#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace radish::cli {

struct CommandHelp {
  const char* name;
  const char* synopsis;               // "query MESH | --id ID [-k 10]"
  const char* summary;                // one line
  std::vector<const char*> flags;     // the command's own flags
  std::vector<const char*> examples;  // full command lines
};

// Every command, in the order `radish --help` lists them.
const std::vector<CommandHelp>& CommandHelps();

// The short overview: the commands with their summaries, where to go next.
std::string OverviewHelp();

// One command's synopsis, flags (with defaults and help) and examples, or
// the shared service flags for "services". Empty for an unknown topic.
std::string TopicHelp(absl::string_view topic);

// The CLI's flags (defined under clients/ or services/) that no topic
// lists: a test keeps it empty, so every flag shows in some help.
std::vector<std::string> FlagsInNoHelp();

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_HELP_H_
