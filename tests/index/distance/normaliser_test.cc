#include "index/distance/normaliser.h"

#include <algorithm>
#include <vector>

#include "gtest/gtest.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::DescriptorGenerator;
using testing::kG;
using testing::kL;

DenseRowSet MakeRows(DescriptorGenerator& gen, size_t first, size_t n) {
  DenseRowSet rows(kG + kL);
  for (size_t i = first; i < first + n; ++i) {
    rows.Add(testing::IdOf(i), testing::RowOf(gen.Next()).data());
  }
  return rows;
}

Normalisers BruteForceMax(const RowSet& rows) {
  Normalisers m{0, 0};
  std::vector<float> a(kG + kL), b(kG + kL);
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t j = 0; j < rows.size(); ++j) {
      ComponentDistances d =
          RowDistances(rows.row(i, a.data()), rows.row(j, b.data()), kG, kL);
      m.m_g = std::max(m.m_g, d.d_g);
      m.m_l = std::max(m.m_l, d.d_l);
    }
  }
  return m;
}

TEST(GlobalNormaliser, ExactModeEqualsAllPairsMaxWhenGrownInBatches) {
  DescriptorGenerator gen(11, /*clusters=*/5);
  DenseRowSet all(kG + kL);
  GlobalNormaliser norm({.exact_limit = 1000}, kG, kL);
  for (int batch = 0; batch < 6; ++batch) {
    DenseRowSet added = MakeRows(gen, batch * 50, 1 + batch * 17);
    norm.Add(all, added);
    for (size_t i = 0; i < added.size(); ++i) {
      all.Add(std::string(added.id(i)), added.row(i));
    }
    const Normalisers want = BruteForceMax(all);
    EXPECT_EQ(norm.value().m_g, want.m_g) << "after batch " << batch;
    EXPECT_EQ(norm.value().m_l, want.m_l) << "after batch " << batch;
    EXPECT_FALSE(norm.approximate());
  }
  GlobalNormaliser fresh({.exact_limit = 1000}, kG, kL);
  fresh.Recompute(all);
  EXPECT_EQ(fresh.value().m_g, norm.value().m_g);
  EXPECT_EQ(fresh.value().m_l, norm.value().m_l);
}

TEST(GlobalNormaliser, ApproximationIsWithinItsProvenBound) {
  for (int clusters : {0, 3, 40}) {
    DescriptorGenerator gen(7 + clusters, clusters, 0.08f);
    DenseRowSet all(kG + kL);
    GlobalNormaliser norm({.exact_limit = 200, .anchors = 4}, kG, kL);
    // Grown past the exact limit in batches, as an index grows.
    for (int batch = 0; batch < 8; ++batch) {
      DenseRowSet added = MakeRows(gen, batch * 250, 250);
      norm.Add(all, added);
      for (size_t i = 0; i < added.size(); ++i) {
        all.Add(std::string(added.id(i)), added.row(i));
      }
    }
    ASSERT_TRUE(norm.approximate());
    const Normalisers diameter = BruteForceMax(all);
    GlobalNormaliser fresh({.exact_limit = 200, .anchors = 4}, kG, kL);
    fresh.Recompute(all);
    for (const GlobalNormaliser* n : {&norm, &fresh}) {
      // The proven bound: D/2 <= M <= D.
      EXPECT_LE(n->value().m_g, diameter.m_g);
      EXPECT_GE(n->value().m_g, diameter.m_g / 2);
      EXPECT_LE(n->value().m_l, diameter.m_l);
      EXPECT_GE(n->value().m_l, diameter.m_l / 2);
      std::printf("clusters=%d %s: M_g/D_g=%.4f M_l/D_l=%.4f\n", clusters,
                  n == &norm ? "incremental" : "recomputed",
                  n->value().m_g / diameter.m_g, n->value().m_l / diameter.m_l);
      // What farthest-point chains achieve in practice (measured: >= 0.94).
      EXPECT_GE(n->value().m_g / diameter.m_g, 0.9) << clusters;
      EXPECT_GE(n->value().m_l / diameter.m_l, 0.9) << clusters;
    }
    RecordProperty(absl::StrFormat("ratio_g_clusters_%d", clusters),
                   absl::StrFormat("%.4f", norm.value().m_g / diameter.m_g));
    RecordProperty(absl::StrFormat("ratio_l_clusters_%d", clusters),
                   absl::StrFormat("%.4f", norm.value().m_l / diameter.m_l));
  }
}

TEST(GlobalNormaliser, RecomputeIsDeterministicInTheContent) {
  DescriptorGenerator gen(5, 4);
  DenseRowSet rows = MakeRows(gen, 0, 600);
  // The same rows in another order.
  DenseRowSet reversed(kG + kL);
  for (size_t i = rows.size(); i-- > 0;) {
    reversed.Add(std::string(rows.id(i)), rows.row(i));
  }
  GlobalNormaliser a({.exact_limit = 100}, kG, kL),
      b({.exact_limit = 100}, kG, kL);
  a.Recompute(rows);
  b.Recompute(reversed);
  EXPECT_EQ(a.value().m_g, b.value().m_g);
  EXPECT_EQ(a.value().m_l, b.value().m_l);
  EXPECT_EQ(a.EncodeAnchors(), b.EncodeAnchors());
}

TEST(GlobalNormaliser, EncodeDecodeRoundTripsAndContinuesIdentically) {
  DescriptorGenerator gen(9, 3);
  DenseRowSet rows = MakeRows(gen, 0, 400);
  GlobalNormaliser a({.exact_limit = 100}, kG, kL);
  a.Add(DenseRowSet(kG + kL), rows);
  ASSERT_TRUE(a.approximate());
  GlobalNormaliser b({.exact_limit = 100}, kG, kL);
  ASSERT_TRUE(b.Decode(a.EncodeMaxima(), a.EncodeAnchors()).ok());
  EXPECT_EQ(b.EncodeMaxima(), a.EncodeMaxima());
  DenseRowSet more = MakeRows(gen, 400, 100);
  a.Add(rows, more);
  b.Add(rows, more);
  EXPECT_EQ(a.value().m_g, b.value().m_g);
  EXPECT_EQ(a.value().m_l, b.value().m_l);
  EXPECT_FALSE(b.Decode("garbage", "").ok());
}

TEST(GlobalNormaliser, RemovalMarksTheMaximaStale) {
  DescriptorGenerator gen(2);
  GlobalNormaliser norm({}, kG, kL);
  norm.Add(DenseRowSet(kG + kL), MakeRows(gen, 0, 10));
  EXPECT_FALSE(norm.stale());
  norm.NoteRemoval();
  EXPECT_TRUE(norm.stale());
  norm.Recompute(MakeRows(gen, 0, 5));
  EXPECT_FALSE(norm.stale());
}

TEST(PerQueryScan, GivesTheLargestDistancesFromTheQuery) {
  DescriptorGenerator gen(4, 2);
  DenseRowSet rows = MakeRows(gen, 0, 300);
  std::vector<float> q = testing::RowOf(gen.Next());
  PerQueryResult r = PerQueryScan(q.data(), rows, kG, kL);
  double mg = 0, ml = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    ComponentDistances d = RowDistances(q.data(), rows.row(i), kG, kL);
    EXPECT_EQ(r.distances[i].d_g, d.d_g);
    EXPECT_EQ(r.distances[i].d_l, d.d_l);
    mg = std::max(mg, d.d_g);
    ml = std::max(ml, d.d_l);
  }
  EXPECT_EQ(r.normalisers.m_g, mg);
  EXPECT_EQ(r.normalisers.m_l, ml);
  EXPECT_GT(mg, 0);
}

}  // namespace
}  // namespace radish::index
