#include "index/search/factory.h"

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace radish::index {
namespace {

TEST(PrefilterFactory, PrintedSpecsParseBackToThemselves) {
  for (const char* s :
       {"exact", "flann-kdtree:trees=4,checks=128",
        "flann-kmeans:branching=32,iterations=5,checks=64",
        "flann-hc:branching=16,trees=2,leaf=50,checks=256,walks=2,pivot_bits=8",
        "flann-hc:branching=16,trees=2,leaf=50,checks=256,walks=1,pivot_bits="
        "32",
        "flann-hc:branching=16,trees=2,leaf=50,checks=256,walks=1,"
        "pivot_bits=auto"}) {
    auto spec = ParsePrefilterSpec(s);
    ASSERT_TRUE(spec.ok()) << s << ": " << spec.status();
    EXPECT_EQ(spec->ToString(), s);
  }
}

TEST(PrefilterFactory, OmittedKeysTakeDefaults) {
  auto spec = ParsePrefilterSpec("flann-kdtree:checks=32");
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(spec->trees, 4);
  EXPECT_EQ(spec->checks, 32);
  EXPECT_EQ(ParsePrefilterSpec("flann-kdtree")->ToString(),
            "flann-kdtree:trees=4,checks=128");
}

// pivot_bits: auto unless given, 8 over plain rows and 32 over a keyed
// table's keys (factory.h).
TEST(PrefilterFactory, PivotBitsAreAutoUnlessGiven) {
  auto spec = ParsePrefilterSpec("flann-hc:checks=64");
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(spec->pivot_bits, PrefilterSpec::kAutoPivotBits);
  EXPECT_EQ(spec->ToString(),
            "flann-hc:branching=32,trees=4,leaf=100,checks=64,walks=1,"
            "pivot_bits=auto");
  EXPECT_EQ(spec->PivotBitsFor(/*keyed=*/false), 8);
  EXPECT_EQ(spec->PivotBitsFor(/*keyed=*/true), 32);
  for (int bits : {8, 32}) {
    auto given = ParsePrefilterSpec(absl::StrCat("flann-hc:pivot_bits=", bits));
    ASSERT_TRUE(given.ok());
    EXPECT_EQ(given->PivotBitsFor(false), bits);
    EXPECT_EQ(given->PivotBitsFor(true), bits);
  }
}

TEST(PrefilterFactory, RejectsBadStringsWithAReason) {
  for (const char* s :
       {"hnsw", "flann-kdtree:trees=0", "flann-kdtree:leaves=3",
        "flann-kdtree:trees=x", "exact:checks=3", "flann-kmeans:branching=1",
        "flann-hc:walks=0", "flann-hc:walks=3", "flann-kdtree:walks=2",
        "flann-hc:pivot_bits=16", "flann-hc:pivot_bits=x",
        "flann-kdtree:pivot_bits=8"}) {
    auto spec = ParsePrefilterSpec(s);
    EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument) << s;
  }
  EXPECT_NE(ParsePrefilterSpec("flann-kdtree:leaves=3")
                .status()
                .message()
                .find("checks, seed, trees"),
            absl::string_view::npos);
  EXPECT_NE(
      ParsePrefilterSpec("flann-hc:walks=3").status().message().find("1 or 2"),
      absl::string_view::npos);
  EXPECT_NE(ParsePrefilterSpec("flann-hc:pivot_bits=16")
                .status()
                .message()
                .find("8, 32 or auto"),
            absl::string_view::npos);
  EXPECT_EQ(ParsePrefilterSpec("flann-hc")->walks, 1);
}

TEST(PrefilterFactory, BuildsAFlannSourceThatFindsAPointItself) {
  std::vector<float> points;
  for (int i = 0; i < 200; ++i) {
    for (int d = 0; d < 8; ++d) points.push_back(static_cast<float>(i * 8 + d));
  }
  std::vector<float> q(points.begin() + 40 * 8, points.begin() + 41 * 8);
  for (const char* s : {"flann-kdtree:trees=2,checks=64",
                        "flann-kmeans:branching=8,iterations=3,checks=64",
                        "flann-hc:branching=8,trees=2,leaf=10,checks=64"}) {
    auto source = BuildCandidateSource(*ParsePrefilterSpec(s), points, 8);
    ASSERT_TRUE(source.ok()) << s << ": " << source.status();
    EXPECT_EQ((*source)->size(), 200u);
    std::vector<uint32_t> out;
    ASSERT_TRUE((*source)->Propose(q.data(), 5, 0, &out).ok());
    ASSERT_FALSE(out.empty()) << s;
    EXPECT_EQ(out[0], 40u) << s;
  }
  EXPECT_FALSE(
      BuildCandidateSource(*ParsePrefilterSpec("exact"), points, 8).ok());
}

}  // namespace
}  // namespace radish::index
