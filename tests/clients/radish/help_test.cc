#include "clients/radish/help.h"

#include <algorithm>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/common/program_flags.h"

namespace radish::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

TEST(Help, EveryFlagOfTheCliIsInSomeHelp) {
  ASSERT_THAT(FlagsDefinedUnder({"clients/"}), Not(IsEmpty()));
  EXPECT_THAT(FlagsInNoHelp(), IsEmpty());
}

TEST(Help, OverviewIsShortAndListsEveryCommand) {
  const std::string overview = OverviewHelp();
  const size_t lines = std::count(overview.begin(), overview.end(), '\n');
  EXPECT_LT(lines, 30u) << overview;
  for (const CommandHelp& c : CommandHelps()) {
    EXPECT_THAT(overview, HasSubstr(std::string("  ") + c.name + " "))
        << c.name;
  }
  EXPECT_THAT(overview, Not(HasSubstr("--profile=")));  // no flag dump
}

TEST(Help, ACommandShowsItsFlagsAndExamplesOnly) {
  const std::string query = TopicHelp("query");
  for (const char* flag :
       {"--k=10", "--id", "--poses", "--weight_local", "--html"}) {
    EXPECT_THAT(query, HasSubstr(flag));
  }
  EXPECT_THAT(query, HasSubstr("radish query chair.obj"));
  EXPECT_THAT(query, HasSubstr("--html hits.html"));
  EXPECT_THAT(query, Not(HasSubstr("--cla")));
  EXPECT_THAT(query, Not(HasSubstr("--tls_ca")));
  const std::string eval = TopicHelp("eval");
  for (const char* flag :
       {"--cla", "--baseline", "--per_class", "--html", "--worst=10"}) {
    EXPECT_THAT(eval, HasSubstr(flag));
  }
  EXPECT_THAT(eval, HasSubstr("--per_class --html report.html"));
  EXPECT_THAT(TopicHelp("services"), HasSubstr("--tls_ca"));
}

TEST(Help, AnUnknownTopicHasNone) { EXPECT_THAT(TopicHelp("quer"), IsEmpty()); }

}  // namespace
}  // namespace radish::cli
