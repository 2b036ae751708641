// PoseGroup (index/search/pose_group.h): what Create refuses, the orbits'
// runs, the key's invariance under every pose and its lower bound on every
// posed distance, checked by brute force on random rows.
#include "index/search/pose_group.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "index/distance/metric.h"

namespace radish::index {
namespace {

constexpr size_t kG = 7;  // 3 blocks of 2, then 1 value no pose moves
constexpr size_t kL = 9;  // 1 value no pose moves, then 4 blocks of 2
constexpr size_t kDim = kG + kL;

using Row = std::vector<float>;

// G's blocks cyclically shifted by a, L's by b, for every (a, b), plus L's
// blocks reversed: not a group's every element, which the bound does not
// need.
std::vector<Permutation> TestPoses() {
  std::vector<Permutation> out;
  for (uint32_t a = 0; a < 3; ++a) {
    for (uint32_t b = 0; b < 4; ++b) {
      Permutation p(kDim);
      for (uint32_t i = 0; i < 6; ++i) p[i] = ((i / 2 + a) % 3) * 2 + i % 2;
      p[6] = 6;
      p[7] = 7;
      for (uint32_t i = 0; i < 8; ++i) {
        p[8 + i] = 8 + ((i / 2 + b) % 4) * 2 + i % 2;
      }
      out.push_back(std::move(p));
    }
  }
  Permutation reversed(kDim);
  std::iota(reversed.begin(), reversed.end(), 0u);
  std::reverse(reversed.begin() + 8, reversed.end());
  out.push_back(std::move(reversed));
  return out;
}

Row Apply(const Permutation& p, const Row& row) {
  Row out(p.size());
  for (size_t i = 0; i < p.size(); ++i) out[i] = row[p[i]];
  return out;
}

Row RandomRow(std::mt19937_64& rng) {
  std::uniform_real_distribution<float> u(0, 1);
  Row row(kDim);
  for (float& v : row) v = u(rng);
  return row;
}

Row KeyOf(const PoseGroup& group, const Row& row) {
  Row key(row.size());
  group.Key(row.data(), key.data());
  return key;
}

std::shared_ptr<const PoseGroup> TestGroup() {
  auto group = PoseGroup::Create(TestPoses(), kG, kL);
  EXPECT_TRUE(group.ok()) << group.status();
  return *group;
}

TEST(PoseGroupTest, RefusesWhatIsNotAGroupOfPermutations) {
  std::vector<Permutation> poses = TestPoses();
  EXPECT_FALSE(PoseGroup::Create({poses[0]}, kG, kL).ok());
  EXPECT_FALSE(PoseGroup::Create({}, kG, kL).ok());
  std::vector<Permutation> short_one = poses;
  short_one[1].pop_back();
  EXPECT_FALSE(PoseGroup::Create(short_one, kG, kL).ok());
  std::vector<Permutation> repeated = poses;
  repeated[1][0] = repeated[1][1];
  EXPECT_FALSE(PoseGroup::Create(repeated, kG, kL).ok());
  std::vector<Permutation> out_of_range = poses;
  out_of_range[1][3] = kDim;
  EXPECT_FALSE(PoseGroup::Create(out_of_range, kG, kL).ok());
  std::vector<Permutation> mixing = poses;
  std::swap(mixing[1][6], mixing[1][7]);  // G's 6 and L's 7 trade places
  const auto mixed = PoseGroup::Create(mixing, kG, kL);
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.status().message().find("between G and L"),
            std::string::npos)
      << mixed.status();
}

TEST(PoseGroupTest, RunsSplitFixedAndMovingCoordinatesByComponent) {
  const auto group = TestGroup();
  ASSERT_EQ(group->fixed().size(), 2u);
  EXPECT_EQ(group->fixed()[0].begin, 6u);
  EXPECT_FALSE(group->fixed()[0].local);
  EXPECT_EQ(group->fixed()[1].begin, 7u);
  EXPECT_TRUE(group->fixed()[1].local);
  size_t moving = 0;
  for (const PoseGroup::Run& r : group->moving()) {
    EXPECT_EQ(r.local, r.begin >= kG);
    EXPECT_TRUE(r.begin + r.size <= kG || r.begin >= kG);
    moving += r.size;
  }
  EXPECT_EQ(moving, kDim - 2);
}

TEST(PoseGroupTest, ExpandPosesEveryRowInEveryPose) {
  const auto group = TestGroup();
  std::mt19937_64 rng(3);
  const Row a = RandomRow(rng), b = RandomRow(rng);
  const float* rows[] = {a.data(), b.data()};
  std::vector<float> storage;
  std::vector<const float*> posed;
  group->Expand(rows, storage, posed);
  ASSERT_EQ(posed.size(), 2 * group->size());
  for (size_t p = 0; p < group->size(); ++p) {
    EXPECT_EQ(Row(posed[p], posed[p] + kDim), Apply(group->permutation(p), a));
    EXPECT_EQ(Row(posed[group->size() + p], posed[group->size() + p] + kDim),
              Apply(group->permutation(p), b));
  }
}

TEST(PoseGroupTest, KeyIsTheSameInEveryPose) {
  const auto group = TestGroup();
  std::mt19937_64 rng(5);
  for (int t = 0; t < 50; ++t) {
    const Row row = RandomRow(rng);
    const Row key = KeyOf(*group, row);
    for (size_t p = 0; p < group->size(); ++p) {
      // Composites of poses too: the key depends on the orbits only.
      const Row posed = Apply(group->permutation(p),
                              Apply(group->permutation((p + 5) % 13), row));
      EXPECT_EQ(KeyOf(*group, posed), key) << "pose " << p;
    }
    // The values no pose moves stay; the rest is a rearrangement.
    EXPECT_EQ(key[6], row[6]);
    EXPECT_EQ(key[7], row[7]);
    Row sorted_key = key, sorted_row = row;
    std::sort(sorted_key.begin(), sorted_key.end());
    std::sort(sorted_row.begin(), sorted_row.end());
    EXPECT_EQ(sorted_key, sorted_row);
  }
}

// For each component and metric: |key(a) - key(b)| <= min over poses p of
// |p(a) - b|, and equality for b a posed copy of a (both 0).
TEST(PoseGroupTest, KeyDistanceBoundsEveryPosedDistanceFromBelow) {
  const auto group = TestGroup();
  std::mt19937_64 rng(7);
  int tight = 0;
  for (int t = 0; t < 300; ++t) {
    const Row a = RandomRow(rng);
    Row b = RandomRow(rng);
    if (t % 10 == 0) b = Apply(group->permutation(t % group->size()), a);
    const Row ka = KeyOf(*group, a), kb = KeyOf(*group, b);
    for (DistanceMetric metric :
         {DistanceMetric::kMeanL1, DistanceMetric::kL2}) {
      const ComponentDistances bound =
          RowDistances(ka.data(), kb.data(), kG, kL, metric);
      double min_g = INFINITY, min_l = INFINITY, min_sum = INFINITY;
      for (size_t p = 0; p < group->size(); ++p) {
        const Row pa = Apply(group->permutation(p), a);
        const ComponentDistances d =
            RowDistances(pa.data(), b.data(), kG, kL, metric);
        min_g = std::min(min_g, d.d_g);
        min_l = std::min(min_l, d.d_l);
        min_sum = std::min(min_sum, 0.3 * d.d_g + 1.7 * d.d_l);
      }
      EXPECT_LE(bound.d_g, min_g + 1e-6);
      EXPECT_LE(bound.d_l, min_l + 1e-6);
      EXPECT_LE(0.3 * bound.d_g + 1.7 * bound.d_l, min_sum + 1e-6);
      if (t % 10 == 0) {
        EXPECT_NEAR(min_sum, 0, 1e-6);
        EXPECT_NEAR(bound.d_g + bound.d_l, 0, 1e-6);
      }
      if (0.3 * bound.d_g + 1.7 * bound.d_l > 0.5 * min_sum) ++tight;
    }
  }
  // Not a vacuous bound: mostly above half the true minimum.
  EXPECT_GT(tight, 300);
}

}  // namespace
}  // namespace radish::index
