#include "clients/radish/eval/results_table.h"

#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish::eval {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::vector<std::string> Lines(const std::string& text) {
  return absl::StrSplit(text, '\n', absl::SkipEmpty());
}

// Every line as long as the header: the columns line up.
void ExpectAligned(const std::string& table) {
  const std::vector<std::string> lines = Lines(table);
  ASSERT_FALSE(lines.empty());
  for (const std::string& line : lines) {
    EXPECT_EQ(line.size(), lines[0].size()) << "'" << line << "'\n" << table;
  }
}

Results WithClasses(const std::string& label, double scale) {
  Results r;
  r.label = label;
  r.per_class = {
      {"chair", 12, 12, {1 * scale, 0.5, 0.25, 0, 0.125, 0, {}}},
      {std::string(40, 'x') + "tail", 3, 3, {0, 0, 0, 0, 0.5, 0, {}}},
  };
  return r;
}

TEST(PerClassTable, OneRowAClassAlignedWithLongNamesCut) {
  const std::string table = FormatPerClassTable({WithClasses("radish", 1)});
  const std::vector<std::string> lines = Lines(table);
  ASSERT_EQ(lines.size(), 3u) << table;
  EXPECT_THAT(lines[0], HasSubstr("class"));
  EXPECT_THAT(lines[0], HasSubstr("size"));
  EXPECT_THAT(lines[0], HasSubstr("NN"));
  EXPECT_THAT(lines[0], HasSubstr("DCG"));
  EXPECT_THAT(lines[0], Not(HasSubstr("label")));
  EXPECT_THAT(lines[1], HasSubstr("chair"));
  EXPECT_THAT(lines[1], HasSubstr("   12  1.0000  0.5000  0.2500  0.1250"));
  EXPECT_THAT(lines[2], HasSubstr(std::string(kMaxNameWidth - 3, 'x') + "..."));
  EXPECT_THAT(lines[2], Not(HasSubstr("tail")));
  ExpectAligned(table);
}

TEST(PerClassTable, OtherResultsStandBesideTheFirst) {
  Results baseline = WithClasses("lightfield-v1.8", 0.5);
  baseline.per_class.pop_back();  // a class it lacks: "-"
  const std::string table =
      FormatPerClassTable({WithClasses("radish", 1), baseline});
  const std::vector<std::string> lines = Lines(table);
  ASSERT_EQ(lines.size(), 5u) << table;
  EXPECT_THAT(lines[0], HasSubstr("label"));
  EXPECT_THAT(lines[1], HasSubstr("chair"));
  EXPECT_THAT(lines[1], HasSubstr("radish"));
  EXPECT_THAT(lines[2], HasSubstr("lightfield-v1.8  0.5000"));
  EXPECT_THAT(lines[2], Not(HasSubstr("chair")));
  EXPECT_THAT(lines[4], HasSubstr("      -       -       -       -"));
  ExpectAligned(table);
}

TEST(MetricsTable, ARowAResultAndSkippedQueriesNoted) {
  Results a = WithClasses("radish", 1), b = WithClasses("shapesph", 1);
  a.metrics.nn = 0.75;
  b.skipped = 2;
  const std::string table = FormatMetricsTable({a, b});
  const std::vector<std::string> lines = Lines(table);
  ASSERT_EQ(lines.size(), 4u) << table;
  EXPECT_THAT(lines[1], HasSubstr("radish"));
  EXPECT_THAT(lines[1], HasSubstr(" 0.7500 "));
  EXPECT_THAT(lines[2], HasSubstr("shapesph"));
  EXPECT_THAT(lines[3], HasSubstr("shapesph: 2 models skipped"));
  EXPECT_EQ(lines[1].size(), lines[0].size());
  EXPECT_EQ(lines[2].size(), lines[0].size());
}

TEST(PrTable, OneRowAResultPerHalf) {
  Results a = WithClasses("radish", 1), b = WithClasses("lf", 1);
  for (int l = 0; l < kRecallLevels; ++l) b.metrics.pr[l] = 0.5;
  EXPECT_EQ(Lines(FormatPrTable({a})).size(), 5u);  // title + 2 × 2
  const std::string two = FormatPrTable({a, b});
  const std::vector<std::string> lines = Lines(two);
  ASSERT_EQ(lines.size(), 7u) << two;
  EXPECT_THAT(lines[1], HasSubstr("recall"));
  EXPECT_THAT(lines[2], HasSubstr("radish"));
  EXPECT_THAT(lines[3], HasSubstr("lf        0.5000"));
  EXPECT_THAT(lines[4], HasSubstr("1.00"));
}

}  // namespace
}  // namespace radish::eval
