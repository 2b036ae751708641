// The command line of the three real programs: help and version exit 0,
// dashed flag names, usage errors exit 2 (issue 21).
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

int RunProgram(std::vector<std::string> argv, std::string* out) {
  return testing::RunCommand(argv, out);
}

TEST(ProgramFlags, EveryProgramPrintsItsVersion) {
  for (const auto& [bin, name] :
       {std::pair{RADISH_CLI_BIN, "radish "},
        std::pair{RADISH_INDEX_BIN, "radish-index "},
        std::pair{RADISH_EXTRACTOR_BIN, "radish-extractor "}}) {
    std::string out;
    EXPECT_EQ(RunProgram({bin, "--version"}, &out), 0) << bin;
    EXPECT_THAT(out, StartsWith(name)) << out;
    EXPECT_THAT(out, HasSubstr(" build)")) << out;
    EXPECT_THAT(out, Not(HasSubstr("NDEBUG"))) << out;
  }
}

TEST(ProgramFlags, CliHelpIsShortAndPerCommand) {
  std::string overview;
  EXPECT_EQ(RunProgram({RADISH_CLI_BIN, "--help"}, &overview), 0);
  EXPECT_THAT(overview, HasSubstr("ingest"));
  EXPECT_LT(std::count(overview.begin(), overview.end(), '\n'), 30);
  std::string help;
  EXPECT_EQ(RunProgram({RADISH_CLI_BIN, "help"}, &help), 0);
  EXPECT_EQ(help, overview);
  std::string query_help, query_flag_help;
  EXPECT_EQ(RunProgram({RADISH_CLI_BIN, "help", "query"}, &query_help), 0);
  EXPECT_EQ(RunProgram({RADISH_CLI_BIN, "query", "--help"}, &query_flag_help),
            0);
  EXPECT_EQ(query_help, query_flag_help);
  EXPECT_THAT(query_help, HasSubstr("--k=10"));
  EXPECT_THAT(query_help, Not(HasSubstr(".cc")));  // no source paths
  std::string out;
  EXPECT_EQ(RunProgram({RADISH_CLI_BIN, "help", "nope"}, &out), 2);
  EXPECT_EQ(RunProgram({RADISH_CLI_BIN}, &out), 2);
}

TEST(ProgramFlags, CliUsageErrorsExitTwoNamingTheFlag) {
  std::string out;
  EXPECT_EQ(RunProgram({RADISH_CLI_BIN, "query", "--kk=3", "x.obj"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("unknown flag --kk"));
  EXPECT_EQ(RunProgram({RADISH_CLI_BIN, "query", "--k", "many", "x.obj"}, &out),
            2);
  EXPECT_THAT(out, HasSubstr("--k"));
  // Dashed and underscored names are the same flag.
  EXPECT_EQ(
      RunProgram({RADISH_CLI_BIN, "ingest", "--id-from=sideways", "x"}, &out),
      2);
  EXPECT_THAT(out, HasSubstr("id_from"));
}

TEST(ProgramFlags, ServersTakeDashedNamesAndShowTheirFlags) {
  for (const char* bin : {RADISH_INDEX_BIN, RADISH_EXTRACTOR_BIN}) {
    std::string help;
    EXPECT_EQ(RunProgram({bin, "--help"}, &help), 0) << bin;
    EXPECT_THAT(help, HasSubstr("--max_connections")) << bin;
    EXPECT_THAT(help, Not(HasSubstr(".cc"))) << bin;
    // A bad value is reported for max_connections, so the dashed name was
    // taken for it (an unknown flag would be reported as unknown).
    std::string out;
    EXPECT_NE(RunProgram({bin, "--max-connections=many"}, &out), 0) << bin;
    EXPECT_THAT(out, HasSubstr("max_connections")) << out;
    EXPECT_THAT(out, Not(HasSubstr("Unknown command line flag"))) << out;
  }
}

}  // namespace
}  // namespace radish
