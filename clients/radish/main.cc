// radish: the command-line client of radish-extractor and radish-index.
// A thin dispatcher: it parses the flags, turns them into the command's
// options (cli_flags.h) and runs the command of the radish_cli library
// (commands.h) on stdout and stderr. Each command is listed in kCommands.
#include <unistd.h>

#include <iostream>
#include <string>
#include <vector>

#include "absl/flags/parse.h"
#include "clients/radish/cli_flags.h"
#include "clients/radish/commands.h"
#include "clients/radish/help.h"
#include "services/common/log_level.h"
#include "services/common/program_flags.h"
#include "services/common/server_main.h"

namespace radish::cli {
namespace {

struct Command {
  const char* name;
  int (*run)(const Args& args, const CommandIo& io);
};

// Each command with its options from the flags.
template <int (*kRun)(const CommonOptions&, const Args&, const CommandIo&)>
int WithCommonOptions(const Args& args, const CommandIo& io) {
  return kRun(CommonOptionsFromFlags(), args, io);
}
int Ingest(const Args& args, const CommandIo& io) {
  return RunIngest(IngestOptionsFromFlags(), args, io);
}
int Query(const Args& args, const CommandIo& io) {
  return RunQuery(QueryOptionsFromFlags(), args, io);
}
int Eval(const Args& args, const CommandIo& io) {
  return RunEval(EvalOptionsFromFlags(), args, io);
}
int Render(const Args& args, const CommandIo& io) {
  return RunRender(RenderOptionsFromFlags(), args, io);
}
int List(const Args& args, const CommandIo& io) {
  return RunList(ListOptionsFromFlags(), args, io);
}
int Import(const Args& args, const CommandIo& io) {
  return RunImport(ImportOptionsFromFlags(), args, io);
}

// The commands; their help is in help.cc, under the same names.
constexpr Command kCommands[] = {
    {"ingest", &Ingest},
    {"query", &Query},
    {"eval", &Eval},
    {"plot", &WithCommonOptions<&RunPlot>},
    {"render", &Render},
    {"stats", &WithCommonOptions<&RunStats>},
    {"delete", &WithCommonOptions<&RunDelete>},
    {"describe", &WithCommonOptions<&RunDescribe>},
    {"list", &List},
    {"export", &WithCommonOptions<&RunExport>},
    {"import", &Import},
};

// `radish help [TOPIC]` and `radish CMD --help`: to stdout, exit 0; an
// unknown topic is a usage error.
int PrintHelp(const std::string& topic) {
  if (topic.empty()) {
    std::cout << OverviewHelp();
    return 0;
  }
  const std::string help = TopicHelp(topic);
  if (help.empty()) {
    std::cerr << "radish: no command or help topic '" << topic << "'\n\n"
              << OverviewHelp();
    return 2;
  }
  std::cout << help;
  return 0;
}

}  // namespace
}  // namespace radish::cli

int main(int argc, char** argv) {
  radish::AcceptDashedFlagNames(argc, argv);
  std::vector<std::string> joined = radish::JoinRepeatedListFlags(argc, argv);
  std::vector<char*> joined_argv = radish::ArgvOf(joined);
  argc = static_cast<int>(joined_argv.size());
  argv = joined_argv.data();
  if (radish::AsksForVersion(argc, argv)) {
    std::cout << radish::VersionLine("radish") << "\n";
    return 0;
  }
  const bool help = radish::AsksForHelp(argc, argv);
  std::vector<char*> kept = radish::WithoutHelpArguments(argc, argv);
  const int kept_argc = static_cast<int>(kept.size());
  if (absl::Status s = radish::CheckFlagArguments(kept_argc, kept.data());
      !s.ok()) {
    std::cerr << "radish: " << s.message()
              << " (radish help COMMAND lists its flags)\n";
    return 2;
  }
  radish::SetUsage(radish::cli::OverviewHelp());
  std::vector<char*> positional =
      absl::ParseCommandLine(kept_argc, kept.data());
  if (!radish::ApplyLogLevelFlag()) return 2;
  const std::string name = positional.size() >= 2 ? positional[1] : "";
  if (name == "help") {
    return radish::cli::PrintHelp(positional.size() >= 3 ? positional[2] : "");
  }
  if (help) return radish::cli::PrintHelp(name);
  if (name.empty()) {
    std::cerr << radish::cli::OverviewHelp();
    return 2;
  }
  if (absl::Status s = radish::cli::LoadChannelSecurityFlags(); !s.ok()) {
    std::cerr << "radish: " << s.message() << "\n";
    return 2;
  }
  const radish::cli::Args args(positional.begin() + 2, positional.end());
  const radish::cli::CommandIo io{std::cout, std::cerr,
                                  isatty(STDOUT_FILENO) == 1};
  for (const radish::cli::Command& c : radish::cli::kCommands) {
    if (name == c.name) return c.run(args, io);
  }
  std::cerr << "radish: unknown command '" << name << "'\n\n"
            << radish::cli::OverviewHelp();
  return 2;
}
