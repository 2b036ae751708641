// radish: the command-line client of radish-extractor and radish-index.
// A thin dispatcher: it parses the flags, turns them into the command's
// options (cli_flags.h) and runs the command of the radish_cli library
// (commands.h) on stdout and stderr. Each command is listed in kCommands.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "clients/radish/cli_flags.h"
#include "clients/radish/commands.h"
#include "services/common/log_level.h"
#include "services/common/server_main.h"

namespace radish::cli {
namespace {

struct Command {
  const char* name;
  const char* synopsis;  // one line for the usage text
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

constexpr Command kCommands[] = {
    {"ingest",
     "ingest PATH... [--force]   describe and store meshes and folders",
     &Ingest},
    {"query",
     "query MESH | --id ID [-k 10] the nearest stored models, streamed",
     &Query},
    {"eval",
     "eval --cla F.cla ...        retrieval metrics (NN FT ST E DCG AP, PR)",
     &Eval},
    {"plot",
     "plot A.json... --out F      PR curves of several results, one SVG",
     &WithCommonOptions<&RunPlot>},
    {"render", "render MESH --out DIR       the 13 views as PNG files",
     &WithCommonOptions<&RunRender>},
    {"stats", "stats [--json]              what radish-index holds",
     &WithCommonOptions<&RunStats>},
    {"delete", "delete ID...                remove stored models",
     &WithCommonOptions<&RunDelete>},
    {"describe", "describe MESH...            each mesh's descriptor",
     &WithCommonOptions<&RunDescribe>},
};

std::string Usage() {
  std::string s = "find 3D models by their shape.\n\nCommands:\n";
  for (const Command& c : kCommands)
    absl::StrAppend(&s, "  radish ", c.synopsis, "\n");
  absl::StrAppend(
      &s,
      "\nExamples:\n"
      "  radish ingest meshes/                  # resumable; --force redoes "
      "all\n"
      "  radish query chair.obj -k 10           # or: radish query --id m42 "
      "--json\n"
      "  radish query --id m42 --exact --component local --normalisation "
      "per-query\n"
      "  radish ingest meshes/ --profile paper  # SPEC's paper-exact "
      "descriptor\n"
      "  radish ingest ShapeNetCore/ --id_from relpath --id_prefix sn/\n"
      "  radish query chair.obj --profile paper --poses 48  # 48 cube poses\n"
      "  radish eval --cla shapes-dev.cla --matrix radish.f32 --json\n"
      "  radish eval --cla shapes-dev.cla --models models.txt \\\n"
      "      --from_matrix lf.f32 --out lf.json --plot pr.svg\n"
      "  radish plot lf.json sph.json --out pr.svg\n"
      "  radish render chair.obj --out views/\n"
      "  radish stats --json\n"
      "  radish delete m42 m43\n"
      "  radish describe chair.obj --json\n"
      "  radish ingest meshes/ --descriptor d2 --index ADDR  # a baseline, "
      "own index\n"
      "  radish eval --descriptor d2 --cla shapes-dev.cla --index ADDR\n"
      "\nServices: --extractor ADDR [127.0.0.1:50051], --index ADDR "
      "[127.0.0.1:50052];\n"
      "start them with `radish-extractor` and `radish-index --data DIR`.\n"
      "Profile: --profile radish [default] describes in the frames none and "
      "cpca with\nsquare-rooted values and ranks with w_local 0.8 and "
      "context_k 20 (the measured\nbest, docs/retrieval.md); --profile paper "
      "is SPEC's paper-exact descriptor.\nIngest and query one index with one "
      "profile.\n"
      "radish --help lists every flag.\n");
  return s;
}

}  // namespace
}  // namespace radish::cli

namespace {

// SPEC §3 spells flags with dashes (--from-matrix); absl names them with
// underscores. Rewrites the name part of every --flag[=value] argument.
void AcceptDashedFlagNames(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    char* a = argv[i];
    if (a[0] != '-' || a[1] != '-') continue;
    for (char* c = a + 2; *c && *c != '='; ++c) {
      if (*c == '-') *c = '_';
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  AcceptDashedFlagNames(argc, argv);
  const std::string usage = radish::cli::Usage();
  radish::SetUsage(usage);
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  if (!radish::ApplyLogLevelFlag()) return 2;
  if (absl::Status s = radish::cli::LoadChannelSecurityFlags(); !s.ok()) {
    std::fprintf(stderr, "radish: %s\n", std::string(s.message()).c_str());
    return 2;
  }
  if (positional.size() < 2) {
    std::fprintf(stderr, "radish: %s", usage.c_str());
    return 2;
  }
  const std::string name = positional[1];
  const radish::cli::Args args(positional.begin() + 2, positional.end());
  const radish::cli::CommandIo io{std::cout, std::cerr,
                                  isatty(STDOUT_FILENO) == 1};
  for (const radish::cli::Command& c : radish::cli::kCommands) {
    if (name == c.name) return c.run(args, io);
  }
  std::fprintf(stderr, "radish: unknown command '%s'\n\n%s", name.c_str(),
               usage.c_str());
  return 2;
}
