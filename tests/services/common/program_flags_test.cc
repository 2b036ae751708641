#include "services/common/program_flags.h"

#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

ABSL_FLAG(int, program_flags_test_count, 3, "a count, for the tests below");
ABSL_FLAG(bool, program_flags_test_switch, false, "a switch");
ABSL_FLAG(std::vector<std::string>, program_flags_test_list, {}, "a list");

namespace radish {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// argv of owned strings (the functions rewrite them in place).
struct Argv {
  explicit Argv(std::vector<std::string> a) : args(std::move(a)) {
    for (std::string& s : args) pointers.push_back(s.data());
  }
  int argc() const { return static_cast<int>(pointers.size()); }
  char** argv() { return pointers.data(); }
  std::vector<std::string> args;
  std::vector<char*> pointers;
};

TEST(AcceptDashedFlagNames, RewritesNamesNotValuesUpToADoubleDash) {
  Argv a({"prog", "--max-k=5", "--id-from", "rel-path", "--x-y=a-b", "-h", "--",
          "--not-a-flag"});
  AcceptDashedFlagNames(a.argc(), a.argv());
  EXPECT_THAT(std::vector<std::string>(a.pointers.begin(), a.pointers.end()),
              ElementsAre("prog", "--max_k=5", "--id_from", "rel-path",
                          "--x_y=a-b", "-h", "--", "--not-a-flag"));
}

TEST(AsksFor, HelpAndVersionInAnyPositionBeforeADoubleDash) {
  for (const char* help : {"--help", "-h", "--helpfull", "--helpshort"}) {
    Argv a({"prog", "query", help});
    EXPECT_TRUE(AsksForHelp(a.argc(), a.argv())) << help;
  }
  Argv version({"prog", "--k=3", "--version"});
  EXPECT_TRUE(AsksForVersion(version.argc(), version.argv()));
  Argv neither({"prog", "query", "--", "--help", "--version"});
  EXPECT_FALSE(AsksForHelp(neither.argc(), neither.argv()));
  EXPECT_FALSE(AsksForVersion(neither.argc(), neither.argv()));
  Argv value({"prog", "help", "--id=--help"});  // a value, not the flag
  EXPECT_FALSE(AsksForHelp(value.argc(), value.argv()));
}

TEST(WithoutHelpArguments, DropsWhatAsksForHelpSeesAndNothingElse) {
  Argv a({"prog", "query", "--help", "-h", "--k=3", "--", "--help"});
  std::vector<char*> kept = WithoutHelpArguments(a.argc(), a.argv());
  EXPECT_THAT(std::vector<std::string>(kept.begin(), kept.end()),
              ElementsAre("prog", "query", "--k=3", "--", "--help"));
  EXPECT_FALSE(AsksForHelp(static_cast<int>(kept.size()), kept.data()));
}

TEST(JoinRepeatedListFlags, EveryUseOfAListFlagCountsAtTheFirstsPlace) {
  Argv a({"prog", "eval", "--program_flags_test_list=a=1", "x.obj",
          "--program_flags_test_count=4", "--program_flags_test_list", "b=2,c",
          "--program_flags_test_count=5", "-program_flags_test_list=d", "--",
          "--program_flags_test_list=e"});
  std::vector<std::string> joined = JoinRepeatedListFlags(a.argc(), a.argv());
  // Other flags stay as they are (absl keeps the last of them), and so does
  // everything after "--".
  EXPECT_THAT(joined, ElementsAre("prog", "eval",
                                  "--program_flags_test_list=a=1,b=2,c,d",
                                  "x.obj", "--program_flags_test_count=4",
                                  "--program_flags_test_count=5", "--",
                                  "--program_flags_test_list=e"));
  std::vector<char*> argv = ArgvOf(joined);
  ASSERT_EQ(argv.size(), joined.size());
  EXPECT_STREQ(argv[2], "--program_flags_test_list=a=1,b=2,c,d");
  EXPECT_TRUE(
      CheckFlagArguments(static_cast<int>(argv.size()), argv.data()).ok());
  EXPECT_THAT(absl::GetFlag(FLAGS_program_flags_test_list),
              ElementsAre("a=1", "b=2", "c", "d"));
}

TEST(JoinRepeatedListFlags, LeavesOneUseEmptyValuesAndAMissingValueAlone) {
  Argv once({"prog", "--program_flags_test_list", "a"});
  EXPECT_THAT(JoinRepeatedListFlags(once.argc(), once.argv()),
              ElementsAre("prog", "--program_flags_test_list=a"));
  Argv empty(
      {"prog", "--program_flags_test_list=", "--program_flags_test_list=b"});
  EXPECT_THAT(JoinRepeatedListFlags(empty.argc(), empty.argv()),
              ElementsAre("prog", "--program_flags_test_list=b"));
  Argv missing({"prog", "--program_flags_test_list"});  // absl's error stays
  EXPECT_THAT(JoinRepeatedListFlags(missing.argc(), missing.argv()),
              ElementsAre("prog", "--program_flags_test_list"));
}

TEST(CheckFlagArguments, AcceptsDefinedFlagsInEverySpelling) {
  Argv a({"prog", "pos", "--program_flags_test_count=4",
          "--program_flags_test_count", "5", "--program_flags_test_switch",
          "--noprogram_flags_test_switch", "-program_flags_test_count=6", "--",
          "--unknown"});
  EXPECT_TRUE(CheckFlagArguments(a.argc(), a.argv()).ok());
}

TEST(CheckFlagArguments, NamesTheFlagOfAUsageError) {
  Argv unknown({"prog", "--program_flags_test_cuont=4"});
  EXPECT_THAT(CheckFlagArguments(unknown.argc(), unknown.argv()).message(),
              HasSubstr("unknown flag --program_flags_test_cuont"));
  Argv missing({"prog", "--program_flags_test_count"});
  EXPECT_THAT(CheckFlagArguments(missing.argc(), missing.argv()).message(),
              HasSubstr("--program_flags_test_count needs a value"));
  Argv bad({"prog", "--program_flags_test_count=many"});
  EXPECT_THAT(CheckFlagArguments(bad.argc(), bad.argv()).message(),
              HasSubstr("bad value \"many\" for --program_flags_test_count"));
  Argv negated({"prog", "--noprogram_flags_test_count"});  // not a bool
  EXPECT_FALSE(CheckFlagArguments(negated.argc(), negated.argv()).ok());
}

TEST(DescribeFlags, ShowsDefaultAndHelpOfNamedFlagsOnly) {
  const std::string text =
      DescribeFlags({"program_flags_test_count", "no_such_flag",
                     "program_flags_test_switch"});
  EXPECT_THAT(text, HasSubstr("  --program_flags_test_count=3\n"
                              "      a count, for the tests below\n"));
  EXPECT_THAT(text, HasSubstr("  --program_flags_test_switch=false\n"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("no_such_flag")));
}

TEST(FlagsDefinedUnder, FindsThisFilesFlags) {
  const std::vector<std::string> names = FlagsDefinedUnder({"tests/services/"});
  EXPECT_THAT(names, ElementsAre("program_flags_test_count",
                                 "program_flags_test_list",
                                 "program_flags_test_switch"));
}

TEST(VersionLine, NamesProgramVersionAndBuildType) {
  const std::string line = VersionLine("radish-index");
  // CMake's project version and build type, as the build passed them.
  EXPECT_THAT(line, ::testing::StartsWith(std::string("radish-index ") +
                                          RADISH_TEST_PROJECT_VERSION + " ("));
  EXPECT_THAT(line, ::testing::EndsWith(std::string(RADISH_TEST_BUILD_TYPE) +
                                        " build)"));
}

}  // namespace
}  // namespace radish
