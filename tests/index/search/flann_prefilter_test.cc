// The FLANN pre-filter over shared raw rows in the weighted L1 space.
#include "index/search/flann_prefilter.h"

#include <random>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/search/factory.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::kG;
using testing::kL;

TEST(WeightedL1, IsTheHybridDistanceUnderItsNormalisers) {
  testing::DescriptorGenerator gen(5);
  const Normalisers m{0.3, 0.07};
  WeightedL1 w;
  w.g_size = kG;
  w.w_g = static_cast<float>(1 / (m.m_g * kG));
  w.w_l = static_cast<float>(1 / (m.m_l * kL));
  for (int i = 0; i < 20; ++i) {
    const std::vector<float> a = testing::RowOf(gen.Next());
    const std::vector<float> b = testing::RowOf(gen.Next());
    const double want =
        Score(Component::kHybrid, RowDistances(a.data(), b.data(), kG, kL), m);
    EXPECT_NEAR(w(a.data(), b.data(), kG + kL), want, 1e-5 * want);
    // accum_dist weighs each coordinate like the full distance.
    double sum = 0;
    for (size_t d = 0; d < kG + kL; ++d) {
      sum += w.accum_dist(a[d], b[d], static_cast<int>(d));
    }
    EXPECT_NEAR(sum, want, 1e-5 * want);
  }
}

TEST(FlannPrefilter, FindsStoredRowsInTheSharedTable) {
  testing::DescriptorGenerator gen(9, 20, 0.05f);
  RowTable table(kG + kL);
  for (size_t i = 0; i < 3000; ++i) {
    table.Append(absl::StrCat(i), i, testing::RowOf(gen.Next()).data());
  }
  for (const char* spec :
       {"flann-kdtree:trees=4,checks=256",
        "flann-hc:branching=16,trees=2,leaf=50,checks=256",
        "flann-kmeans:branching=16,iterations=3,checks=256"}) {
    auto source = BuildCandidateSource(
        *ParsePrefilterSpec(spec), table.Freeze(), kG, 1.0f / kG, 4.0f / kL);
    ASSERT_TRUE(source.ok()) << source.status();
    EXPECT_EQ((*source)->size(), 3000u);
    // The rows are shared, not copied: the source's own part is less than
    // one copy of them (k-means keeps a double centre per node, so at this
    // small n it comes closest).
    EXPECT_LT((*source)->memory_bytes(), 3000 * (kG + kL) * sizeof(float))
        << spec;
    int found = 0;
    std::vector<float> scratch(kG + kL);
    for (size_t i = 0; i < 3000; i += 100) {
      std::vector<uint32_t> points;
      ASSERT_TRUE(
          (*source)->Propose(table.row(i, scratch.data()), 5, 0, &points).ok());
      for (uint32_t p : points) found += p == i;
    }
    EXPECT_EQ(found, 30) << spec;
  }
}

// A build is a function of its content and seed: FLANN's own centre chooser
// seeded itself from std::random_device, so two builds proposed differently.
TEST(FlannPrefilter, HierarchicalBuildsAreRepeatableForASeed) {
  testing::DescriptorGenerator gen(11, 20, 0.05f);
  RowTable table(kG + kL);
  for (size_t i = 0; i < 4000; ++i) {
    table.Append(absl::StrCat(i), i, testing::RowOf(gen.Next()).data());
  }
  std::vector<std::vector<float>> queries;
  for (int i = 0; i < 40; ++i) queries.push_back(testing::RowOf(gen.Next()));
  // Few checks, so that the proposals depend on the tree.
  auto proposals = [&](const std::string& spec) {
    auto source = BuildCandidateSource(
        *ParsePrefilterSpec(spec), table.Freeze(), kG, 1.0f / kG, 4.0f / kL);
    EXPECT_TRUE(source.ok()) << source.status();
    std::vector<std::vector<uint32_t>> out(queries.size());
    for (size_t q = 0; q < queries.size() && source.ok(); ++q) {
      EXPECT_TRUE((*source)->Propose(queries[q].data(), 10, 0, &out[q]).ok());
    }
    return out;
  };
  for (const char* kind : {"flann-hc:branching=8,trees=2,leaf=16,checks=24",
                           "flann-kmeans:branching=8,iterations=2,checks=24"}) {
    const std::string spec(kind);
    const auto first = proposals(spec + ",seed=3");
    EXPECT_EQ(proposals(spec + ",seed=3"), first) << spec;
    EXPECT_EQ(proposals(spec + ",seed=3"), first) << spec;
    // And the seed is what chooses the tree.
    EXPECT_NE(proposals(spec + ",seed=4"), first) << spec;
  }
}

}  // namespace
}  // namespace radish::index
