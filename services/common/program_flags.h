// What the three programs share on their command line: --help and --version
// that print to stdout and exit 0 (absl's exit 1 and list build paths),
// flag names with dashes or underscores, and one version line.
#ifndef RADISH_SERVICES_COMMON_PROGRAM_FLAGS_H_
#define RADISH_SERVICES_COMMON_PROGRAM_FLAGS_H_

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace radish {

// "radish-index 0.1.0 (v0.1.0-12-gabc1234, Release build)": the project
// version from CMake, `git describe` when built from a git checkout, and the
// build type.
std::string VersionLine(absl::string_view program);

// Rewrites every --flag-name[=value] to --flag_name[=value] in place, up to
// a bare "--" (after which arguments are positional). Values are untouched.
void AcceptDashedFlagNames(int argc, char** argv);

// Whether argv asks for --version, or for help: --help, -h, --helpfull or
// --helpshort (anywhere before a bare "--").
bool AsksForVersion(int argc, char** argv);
bool AsksForHelp(int argc, char** argv);
// argv without the help arguments AsksForHelp sees (argv[0] and everything
// after a bare "--" kept), for a program that answers help itself after
// absl has parsed the rest.
std::vector<char*> WithoutHelpArguments(int argc, char** argv);

// absl keeps only the last value of a repeated flag; for list flags
// (std::vector<std::string>) every use counts here: `--filter a=1 --filter
// b=2` becomes `--filter=a=1,b=2` at the first one's place. Returns the new
// arguments (argv[0] and everything after a bare "--" as they are); ArgvOf
// gives them as a char* vector for absl.
std::vector<std::string> JoinRepeatedListFlags(int argc, char** argv);
std::vector<char*> ArgvOf(std::vector<std::string>& args);

// Every --flag of argv (up to a bare "--") names a defined flag and has a
// value it accepts, so that a usage error gets exit code 2 and a message
// naming the flag rather than absl's exit 1. InvalidArgumentError otherwise.
// Parses the values into the flags; absl::ParseCommandLine parses them again.
absl::Status CheckFlagArguments(int argc, char** argv);

// The flags whose definition is in a file under one of `dirs` (e.g.
// "services/"), sorted by name.
std::vector<std::string> FlagsDefinedUnder(
    const std::vector<std::string>& dirs);

// "  --name=DEFAULT\n      help text, wrapped\n" for each named flag; a
// name that is not a flag is skipped.
std::string DescribeFlags(const std::vector<std::string>& names);

// For radish-extractor and radish-index: handles --version and --help
// (usage, then every flag defined under services/) on `out` and returns the
// exit code 0, or nullopt when neither is asked for.
std::optional<int> HandleServerHelpAndVersion(int argc, char** argv,
                                              absl::string_view program,
                                              absl::string_view usage,
                                              std::ostream& out);

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_PROGRAM_FLAGS_H_
