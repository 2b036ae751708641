// Orbit ranks (index/search/orbit_ranks.h): random rows, with ties, signed
// zeros and odd floats within orbits, come back from key and ranks bit for
// bit; the key is PoseGroup::Key's; and ranking over a keyed RowTable gives
// exactly what ranking over the same rows stored as floats gives.
#include "index/search/orbit_ranks.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/distance/row_set.h"
#include "index/search/pose_rank.h"
#include "index/search/rank.h"
#include "index/search/row_table.h"

namespace radish::index {
namespace {

constexpr size_t kG = 7;   // 2 blocks of 3 swapped, then 1 value no pose moves
constexpr size_t kL = 25;  // 4 views of 6 values cycled, then 1 fixed value
constexpr size_t kDim = kG + kL;

// Orbits of 2 (G), of 4 (L) and fixed values: the 8 combinations.
std::vector<Permutation> Poses() {
  std::vector<Permutation> out;
  for (uint32_t a = 0; a < 2; ++a) {
    for (uint32_t b = 0; b < 4; ++b) {
      Permutation p(kDim);
      for (uint32_t i = 0; i < 6; ++i) p[i] = ((i / 3 + a) % 2) * 3 + i % 3;
      p[6] = 6;
      for (uint32_t i = 0; i < 24; ++i) {
        p[kG + i] = kG + ((i / 6 + b) % 4) * 6 + i % 6;
      }
      p[kDim - 1] = kDim - 1;
      out.push_back(std::move(p));
    }
  }
  return out;
}

std::shared_ptr<const PoseGroup> Group() {
  return *PoseGroup::Create(Poses(), kG, kL);
}

// Values from a small set (ties within orbits are common), +0 and -0
// among them; every 7th row continuous.
std::vector<float> RandomRow(std::mt19937_64& rng, size_t dim, size_t i) {
  std::vector<float> row(dim);
  std::uniform_real_distribution<float> u(0, 1);
  for (float& v : row) {
    if (i % 7 == 0) {
      v = u(rng);
      continue;
    }
    switch (rng() % 5) {
      case 0:
        v = 0.0f;
        break;
      case 1:
        v = -0.0f;
        break;
      case 2:
        v = 0.25f;
        break;
      case 3:
        v = 0.5f;
        break;
      default:
        v = u(rng) < 0.5f ? 1.0f : 0.125f;
    }
  }
  return row;
}

bool SameBits(const float* a, const float* b, size_t n) {
  return std::memcmp(a, b, n * sizeof(float)) == 0;
}

void ExpectRoundTrip(const PoseGroup& group, const std::vector<float>& row,
                     const std::string& what) {
  const size_t dim = group.dim();
  std::vector<float> key(dim), back(dim), want_key(dim);
  std::vector<uint8_t> ranks(group.moving_count());
  EncodeRow(group, row.data(), key.data(), ranks.data());
  DecodeRow(group, key.data(), ranks.data(), back.data());
  EXPECT_TRUE(SameBits(back.data(), row.data(), dim)) << what;
  // Ranks are ranks: each below its orbit's size, each used once.
  const uint8_t* r = ranks.data();
  for (size_t o = 0; o < group.orbit_count(); ++o) {
    const size_t n = group.orbit(o).size();
    std::vector<bool> used(n, false);
    for (size_t i = 0; i < n; ++i) {
      ASSERT_LT(r[i], n) << what;
      EXPECT_FALSE(used[r[i]]) << what;
      used[r[i]] = true;
    }
    r += n;
  }
  bool finite = true;
  for (float v : row) finite = finite && !std::isnan(v);
  if (finite) {
    // PoseGroup::Key's, up to the order of values that compare equal.
    group.Key(row.data(), want_key.data());
    EXPECT_EQ(key, want_key) << what;
  }
}

TEST(OrbitRanks, RowsComeBackBitForBit) {
  const std::shared_ptr<const PoseGroup> group = Group();
  ASSERT_EQ(group->orbit_count(), 3u + 6u);  // 3 of 2 in G, 6 of 4 in L
  ASSERT_EQ(group->moving_count(), 30u);
  ASSERT_EQ(group->largest_orbit(), 4u);
  ASSERT_TRUE(RanksFit(*group));
  std::mt19937_64 rng(3);
  for (size_t i = 0; i < 500; ++i) {
    ExpectRoundTrip(*group, RandomRow(rng, kDim, i), absl::StrCat("row ", i));
  }
  // Whole orbits of one value, of +0 and -0 mixed, and odd floats.
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float tiny = std::numeric_limits<float>::denorm_min();
  for (const std::vector<float>& values :
       {std::vector<float>{0.5f}, std::vector<float>{0.0f, -0.0f},
        std::vector<float>{inf, -inf, tiny, -tiny, 0.0f},
        std::vector<float>{nan, 1.0f, -nan, 0.0f}}) {
    for (size_t t = 0; t < 20; ++t) {
      std::vector<float> row(kDim);
      for (float& v : row) v = values[rng() % values.size()];
      ExpectRoundTrip(*group, row, absl::StrCat(values.size(), " values"));
    }
  }
}

TEST(OrbitRanks, OrbitsOfUpTo256ValuesFitOneByte) {
  // One orbit of 256 coordinates (a cycle), then one of 2.
  const size_t dim = 258;
  Permutation shift(dim), swap(dim);
  std::iota(shift.begin(), shift.end(), 0u);
  std::iota(swap.begin(), swap.end(), 0u);
  for (uint32_t i = 0; i < 256; ++i) shift[i] = (i + 1) % 256;
  std::swap(swap[256], swap[257]);
  auto group = PoseGroup::Create({shift, swap}, 0, dim);
  ASSERT_TRUE(group.ok()) << group.status();
  EXPECT_EQ((*group)->largest_orbit(), 256u);
  ASSERT_TRUE(RanksFit(**group));
  std::mt19937_64 rng(5);
  for (size_t i = 0; i < 50; ++i) {
    ExpectRoundTrip(**group, RandomRow(rng, dim, i), absl::StrCat("row ", i));
  }
  // One more coordinate in the cycle: no longer one byte.
  Permutation longer(dim + 1);
  std::iota(longer.begin(), longer.end(), 0u);
  for (uint32_t i = 0; i < 257; ++i) longer[i] = (i + 1) % 257;
  Permutation identity(dim + 1);
  std::iota(identity.begin(), identity.end(), 0u);
  auto big = PoseGroup::Create({longer, identity}, 0, dim + 1);
  ASSERT_TRUE(big.ok()) << big.status();
  EXPECT_FALSE(RanksFit(**big));
}

void ExpectSame(const std::vector<ScoredRow>& got,
                const std::vector<ScoredRow>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].row, want[i].row) << what << " rank " << i;
    EXPECT_EQ(got[i].score, want[i].score) << what << " rank " << i;
  }
}

void ExpectSame(const std::vector<SearchResult>& got,
                const std::vector<SearchResult>& want,
                const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].id, want[i].id) << what << " rank " << i;
    EXPECT_EQ(got[i].d, want[i].d) << what << " rank " << i;
    EXPECT_EQ(got[i].d_g, want[i].d_g) << what << " rank " << i;
    EXPECT_EQ(got[i].d_l, want[i].d_l) << what << " rank " << i;
  }
}

// What the index's rankings make of a keyed table is what they make of the
// same rows kept as floats, bit for bit, through removals too.
TEST(OrbitRanks, RankingAKeyedTableIsRankingItsRows) {
  const std::shared_ptr<const PoseGroup> group = Group();
  RowTable table(kDim, group);
  std::mt19937_64 rng(7);
  const size_t n = RowTable::kChunkRows + 300;
  std::vector<std::vector<float>> rows;  // as appended, by document
  for (size_t i = 0; i < n; ++i) {
    std::vector<float> row = RandomRow(rng, kDim, i);
    if (i > 0 && i % 5 == 0) {  // exact duplicates too, in another pose
      const std::vector<float>& earlier = rows[rng() % i];
      const Permutation& p = group->permutation(rng() % group->size());
      for (size_t d = 0; d < kDim; ++d) row[d] = earlier[p[d]];
    }
    table.Append(absl::StrCat("item-", 5000 - i), i, row.data());
    rows.push_back(std::move(row));
  }
  for (size_t i = 0; i < 200; ++i) {  // some twice: no-ops
    table.Remove(absl::StrCat("item-", 5000 - (rng() % n)));
  }
  // The same rows in the same order, kept as floats.
  DenseRowSet dense(kDim);
  for (size_t r = 0; r < table.size(); ++r) {
    dense.Add(std::string(table.id(r)), rows[table.doc(r)].data());
  }
  auto table_key = [&](size_t r, float*) { return table.key(r); };
  const RowKeys keys(table_key);
  std::vector<size_t> candidates;
  for (int i = 0; i < 400; ++i) candidates.push_back(rng() % table.size());
  for (Component c :
       {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
    const ScoreParams p{kG, kL, DistanceMetric::kMeanL1, c, {0.4, 0.17}};
    for (size_t qi : {0, 5, 700}) {
      const std::vector<float> q = RowCopy(dense, qi, kDim);
      const float* query = q.data();
      const PosedQuery posed(group.get(), absl::MakeConstSpan(&query, 1), p);
      const PosedQuery plain(nullptr, absl::MakeConstSpan(&query, 1), p);
      const std::string what = absl::StrCat(ComponentName(c), " q ", qi);
      for (size_t k : {1, 10, 50}) {
        const std::string at = absl::StrCat(what, " k ", k);
        ExpectSame(PosesTopK(posed, table, nullptr, k, &keys),
                   PosesTopK(posed, dense, nullptr, k, nullptr), at);
        ExpectSame(PosesTopK(posed, table, &candidates, k, &keys),
                   PosesTopK(posed, dense, &candidates, k, nullptr),
                   at + " candidates");
        ExpectSame(ExhaustiveTopK(query, table, p, k),
                   ExhaustiveTopK(query, dense, p, k), at + " one pose");
        ExpectSame(RerankTopK(query, table, candidates, p, k),
                   RerankTopK(query, dense, candidates, p, k),
                   at + " one pose, candidates");
        ExpectSame(PosesTopK(plain, table, nullptr, k, nullptr),
                   PosesTopK(plain, dense, nullptr, k, nullptr),
                   at + " unposed");
      }
      const std::vector<ScoredRow> top =
          PosesTopK(posed, dense, nullptr, 20, nullptr);
      ExpectSame(PosesToResults(posed, table, top),
                 PosesToResults(posed, dense, top), what + " results");
      ExpectSame(ToResults(query, table, p, top),
                 ToResults(query, dense, p, top), what + " one-pose results");
      const Normalisers got = PosesMaxima(posed, table),
                        want = PosesMaxima(posed, dense);
      EXPECT_EQ(got.m_g, want.m_g) << what;
      EXPECT_EQ(got.m_l, want.m_l) << what;
    }
  }
}

}  // namespace
}  // namespace radish::index
