#include "clients/radish/eval/cla.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish::eval {
namespace {

using ::testing::HasSubstr;

constexpr char kGood[] =
    "PSB 1\n"
    "3 6\n"
    "\n"
    "B 0 2\n"
    "b1\n"
    "b2\n"
    "\n"
    "C 0 1\n"
    "c1\n"
    "\n"
    "A 0 3\n"
    "a1\n"
    "a2\n"
    "a3\n";

std::string Error(absl::string_view text) {
  absl::StatusOr<Classification> c = ParseCla(text, "t.cla");
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(c.status().message());
}

TEST(Cla, ParsesClassesInFileOrder) {
  absl::StatusOr<Classification> c = ParseCla(kGood);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->classes().size(), 3u);
  EXPECT_EQ(c->classes()[0].name, "B");
  EXPECT_EQ(c->classes()[2].models,
            (std::vector<std::string>{"a1", "a2", "a3"}));
  EXPECT_EQ(c->model_count(), 6u);
  EXPECT_EQ(c->ModelsInOrder(),
            (std::vector<std::string>{"b1", "b2", "c1", "a1", "a2", "a3"}));
  EXPECT_EQ(c->ClassOf("c1"), 1);
  EXPECT_EQ(c->ClassOf("zz"), std::nullopt);
}

TEST(Cla, ToleratesCrlfTabsAndMissingBlankLines) {
  absl::StatusOr<Classification> c =
      ParseCla("PSB 1\r\n2 3\r\nX\t0\t2\r\nx1\r\nx2\r\nY 0 1\r\ny1");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->ModelsInOrder(), (std::vector<std::string>{"x1", "x2", "y1"}));
}

TEST(Cla, AcceptsAnEmptyParentClass) {
  absl::StatusOr<Classification> c =
      ParseCla("PSB 1\n2 1\nanimal 0 0\ndog animal 1\nd1\n");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->classes()[1].parent, "animal");
}

TEST(Cla, RoundTripsThroughFormatCla) {
  absl::StatusOr<Classification> c = ParseCla(kGood);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(FormatCla(*c), kGood);
}

TEST(Cla, RejectsAMissingHeader) {
  EXPECT_THAT(Error(""), HasSubstr("t.cla: empty"));
  EXPECT_THAT(Error("3 6\n"),
              HasSubstr("t.cla line 1: expected the header 'PSB 1'"));
  EXPECT_THAT(Error("PSB 2\n1 1\nA 0 1\na\n"),
              HasSubstr("unsupported PSB format version '2'"));
  EXPECT_THAT(Error("PSB 1\n"), HasSubstr("ends after the header"));
  EXPECT_THAT(Error("PSB 1\nthree 6\n"),
              HasSubstr("line 2: expected 'numClasses numModels'"));
}

TEST(Cla, RejectsCountsThatDisagree) {
  EXPECT_THAT(Error("PSB 1\n2 2\nA 0 2\na1\na2\n"),
              HasSubstr("declares 2 classes but the file has 1"));
  EXPECT_THAT(
      Error("PSB 1\n1 3\nA 0 2\na1\na2\n"),
      HasSubstr("declares 3 models but the classes' counts add up to 2"));
  EXPECT_THAT(
      Error("PSB 1\n1 2\nA 0 2\na1\na2\nB 0 1\nb1\n"),
      HasSubstr(
          "line 6: class 'B' is beyond the 1 classes the header declares"));
  // A class with more model lines than its count: the extra line is read as
  // a class header.
  EXPECT_THAT(
      Error("PSB 1\n2 3\nA 0 1\na1\na2\nB 0 2\nb1\nb2\n"),
      HasSubstr(
          "line 5: expected a class header 'name parent count', found 'a2'"));
  EXPECT_THAT(
      Error("PSB 1\n1 3\nA 0 3\na1\na2\n"),
      HasSubstr(
          "class 'A' (line 3) declares 3 models but the file ends after 2"));
  EXPECT_THAT(
      Error("PSB 1\n1 1\nA 0 x\na1\n"),
      HasSubstr(
          "line 3: class 'A': model count 'x' is not a non-negative integer"));
}

TEST(Cla, RejectsDuplicates) {
  EXPECT_THAT(
      Error("PSB 1\n2 3\nA 0 2\na1\na2\nB 0 1\na1\n"),
      HasSubstr(
          "line 7: model 'a1' is listed twice (first on line 4 in class 'A')"));
  EXPECT_THAT(Error("PSB 1\n2 2\nA 0 1\na1\nA 0 1\na2\n"),
              HasSubstr("line 5: class 'A' was already declared on line 3"));
}

TEST(ModelList, ParsesIdsAndRejectsDuplicates) {
  absl::StatusOr<std::vector<std::string>> ids =
      ParseModelList("a1\n  a2 \n\nb1\n");
  ASSERT_TRUE(ids.ok()) << ids.status();
  EXPECT_EQ(*ids, (std::vector<std::string>{"a1", "a2", "b1"}));
  absl::StatusOr<std::vector<std::string>> dup =
      ParseModelList("a1\na2\na1\n", "m.txt");
  ASSERT_FALSE(dup.ok());
  EXPECT_THAT(
      dup.status().message(),
      HasSubstr("m.txt line 3: model 'a1' is listed twice (first on line 1)"));
  EXPECT_FALSE(ParseModelList("a1 a2\n").ok());
  EXPECT_FALSE(ParseModelList("\n\n").ok());
}

TEST(Cla, ReadingAMissingFileNamesIt) {
  absl::StatusOr<Classification> c = ReadClaFile("/nonexistent/x.cla");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(c.status().message(), HasSubstr("/nonexistent/x.cla"));
}

}  // namespace
}  // namespace radish::eval
