// Contextual ranking (search/context.h, SearchOptions::context_k): checked
// against a brute-force contextual dissimilarity computed here from the
// index's own plain distances.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "index/index.h"
#include "index/index_testing.h"
#include "index/search/context.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::DescriptorGenerator;

IndexOptions TestOptions(size_t prefilter_min_items = 100000) {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.backend.prefilter_min_items = prefilter_min_items;
  o.normaliser.exact_limit = 3000;
  return o;
}

// The top 10 by contextual ranking over k = 10, local weight 0.8.
SearchOptions ContextualTop10() {
  SearchOptions o;
  o.k = 10;
  o.context_k = 10;
  o.weight_local = 0.8;
  return o;
}

// An index over `items` with its pre-filter built; null if that failed.
std::unique_ptr<Index> PrefilteredIndex(
    const std::vector<DescriptorRecord>& items,
    const IndexOptions& o = TestOptions(1000)) {
  absl::StatusOr<std::unique_ptr<Index>> index =
      Index::Create(NewMemoryStore(), o);
  if (!index.ok() || !(*index)->Upsert(items).ok()) return nullptr;
  IndexTesting::WaitForPrefilter(**index);
  if ((*index)->Stats().backend.prefilter_items == 0) return nullptr;
  return *std::move(index);
}

TEST(NeighbourhoodRadiusTest, MeanOfTheNearestOthers) {
  const std::vector<ScoredRow> s = {{0, 7}, {1, 3}, {2, 4}, {4, 5}};
  EXPECT_DOUBLE_EQ(NeighbourhoodRadius(s, 2, 7), 1.5);  // itself left out
  EXPECT_DOUBLE_EQ(NeighbourhoodRadius(s, 2, std::nullopt), 0.5);
  EXPECT_DOUBLE_EQ(NeighbourhoodRadius(s, 10, 7), 7.0 / 3);  // fewer than k
  EXPECT_DOUBLE_EQ(NeighbourhoodRadius({{0, 7}}, 3, 7), 1);  // no neighbour
  EXPECT_DOUBLE_EQ(NeighbourhoodRadius({{0, 1}, {0, 2}}, 2, std::nullopt),
                   kMinContextRadius);  // copies
}

// Every item's plain distance to every item, from exact searches.
std::vector<std::vector<double>> PlainMatrix(
    const Index& index, const std::vector<DescriptorRecord>& items, double w) {
  const size_t n = items.size();
  std::vector<std::vector<double>> d(n, std::vector<double>(n));
  for (size_t i = 0; i < n; ++i) {
    SearchOptions o;
    o.k = static_cast<int>(n);
    o.exact = true;
    o.weight_local = w;
    auto r = index.SearchById(items[i].id, o);
    EXPECT_TRUE(r.ok()) << r.status();
    for (const SearchResult& x : *r) {
      const size_t j = std::stoul(x.id.substr(1));
      d[i][j] = x.d;
    }
  }
  return d;
}

// The contextual ranking of query i, brute force.
std::vector<std::pair<double, std::string>> Contextual(
    const std::vector<std::vector<double>>& d,
    const std::vector<DescriptorRecord>& items, size_t i, size_t k) {
  const size_t n = d.size();
  auto radius = [&](size_t x) {
    std::vector<double> others;
    for (size_t j = 0; j < n; ++j)
      if (j != x) others.push_back(d[x][j]);
    std::sort(others.begin(), others.end());
    double sum = 0;
    for (size_t j = 0; j < k; ++j) sum += others[j];
    return std::max(sum / k, kMinContextRadius);
  };
  const double rq = radius(i);
  std::vector<std::pair<double, std::string>> out;
  for (size_t j = 0; j < n; ++j) {
    out.emplace_back(d[i][j] / std::sqrt(rq * radius(j)), items[j].id);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void ExpectContextualEqualsBruteForce(
    const Index& index, const std::vector<DescriptorRecord>& items, size_t k,
    double w) {
  const auto d = PlainMatrix(index, items, w);
  for (size_t i = 0; i < items.size(); i += 7) {
    SCOPED_TRACE(items[i].id);
    SearchOptions o;
    o.k = 25;
    o.exact = true;
    o.weight_local = w;
    o.context_k = static_cast<int>(k);
    auto got = index.SearchById(items[i].id, o);
    ASSERT_TRUE(got.ok()) << got.status();
    const auto want = Contextual(d, items, i, k);
    ASSERT_EQ(got->size(), 25u);
    for (size_t r = 0; r < got->size(); ++r) {
      EXPECT_EQ((*got)[r].id, want[r].second) << "rank " << r;
      EXPECT_NEAR((*got)[r].d, want[r].first, 1e-9 * want[r].first);
    }
  }
}

TEST(ContextSearchTest, ExactEqualsBruteForce) {
  DescriptorGenerator gen(5, /*clusters=*/6);
  const std::vector<DescriptorRecord> items = gen.Records(0, 200);
  auto index = Index::Create(NewMemoryStore(), TestOptions());
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(items).ok());
  for (double w : {0.5, 0.8}) {
    for (size_t k : {1, 10}) {
      SCOPED_TRACE(::testing::Message() << "w " << w << " k " << k);
      ExpectContextualEqualsBruteForce(**index, items, k, w);
    }
  }
}

// The radii are computed by several threads a chunk of 256 items at a time:
// every thread count gives the brute-force ranking (1,100 items: 5 chunks).
TEST(ContextSearchTest, RadiiOnSeveralThreadsEqualBruteForce) {
  DescriptorGenerator gen(6, /*clusters=*/8);
  const std::vector<DescriptorRecord> items = gen.Records(0, 1100);
  for (int threads : {1, 3}) {
    SCOPED_TRACE(::testing::Message() << threads << " threads");
    IndexOptions o = TestOptions();
    o.context_threads = threads;
    // Over it, radii come from the chunked computation (inside the search:
    // background_rebuild is off).
    o.context_sync_max_items = 100;
    auto index = Index::Create(NewMemoryStore(), o);
    ASSERT_TRUE(index.ok());
    ASSERT_TRUE((*index)->Upsert(items).ok());
    const auto d = PlainMatrix(**index, items, 0.5);
    for (size_t i : {0, 257, 1099}) {
      SearchOptions so;
      so.k = 10;
      so.exact = true;
      so.context_k = 5;
      auto got = (*index)->SearchById(items[i].id, so);
      ASSERT_TRUE(got.ok()) << got.status();
      const auto want = Contextual(d, items, i, 5);
      ASSERT_EQ(got->size(), 10u);
      for (size_t r = 0; r < 10; ++r) {
        EXPECT_EQ((*got)[r].id, want[r].second)
            << "query " << i << " rank " << r;
        EXPECT_NEAR((*got)[r].d, want[r].first, 1e-9) << i << " " << r;
      }
    }
  }
}

TEST(ContextSearchTest, RadiiFollowWrites) {
  DescriptorGenerator gen(6, /*clusters=*/4);
  std::vector<DescriptorRecord> items = gen.Records(0, 120);
  auto index = Index::Create(NewMemoryStore(), TestOptions());
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(items).ok());
  ExpectContextualEqualsBruteForce(**index, items, 10, 0.8);
  EXPECT_EQ((*index)->Stats().context_radii, 120u);
  // New items change old items' neighbourhoods: cached radii must not stay.
  std::vector<DescriptorRecord> more = gen.Records(120, 80);
  ASSERT_TRUE((*index)->Upsert(more).ok());
  items.insert(items.end(), more.begin(), more.end());
  ExpectContextualEqualsBruteForce(**index, items, 10, 0.8);
  // A delete too (ids stay dense: remove the last ones).
  std::vector<std::string> gone;
  for (size_t i = 180; i < 200; ++i) gone.push_back(items[i].id);
  ASSERT_TRUE((*index)->Delete(gone).ok());
  items.resize(180);
  ExpectContextualEqualsBruteForce(**index, items, 10, 0.8);
}

TEST(ContextSearchTest, ChangesTheOrderAndKeepsTheQueryFirst) {
  DescriptorGenerator gen(7, /*clusters=*/5, 0.2f);
  const std::vector<DescriptorRecord> items = gen.Records(0, 150);
  auto index = Index::Create(NewMemoryStore(), TestOptions());
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(items).ok());
  size_t differing = 0;
  for (size_t i = 0; i < items.size(); i += 5) {
    SearchOptions plain;
    plain.k = 30;
    plain.exact = true;
    SearchOptions ctx = plain;
    ctx.context_k = 10;
    auto a = (*index)->SearchById(items[i].id, plain);
    auto b = (*index)->SearchById(items[i].id, ctx);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ((*b)[0].id, items[i].id);  // itself, at 0
    EXPECT_EQ((*b)[0].d, 0);
    for (size_t r = 0; r < 30; ++r) {
      if ((*a)[r].id != (*b)[r].id) {
        ++differing;
        break;
      }
    }
    // d_g, d_l stay the raw distances.
    for (const SearchResult& x : *b) {
      auto same =
          std::find_if(a->begin(), a->end(),
                       [&](const SearchResult& y) { return y.id == x.id; });
      if (same != a->end()) {
        EXPECT_EQ(same->d_g, x.d_g);
        EXPECT_EQ(same->d_l, x.d_l);
      }
    }
  }
  EXPECT_GT(differing, 0u) << "contextual ranking never changed an order";
}

TEST(ContextSearchTest, IdenticalCopiesStayFinite) {
  DescriptorGenerator gen(8);
  std::vector<DescriptorRecord> items = gen.Records(0, 30);
  for (size_t i = 1; i < 5; ++i) items[i].descriptor = items[0].descriptor;
  auto index = Index::Create(NewMemoryStore(), TestOptions());
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(items).ok());
  SearchOptions o;
  o.k = 30;
  o.context_k = 3;
  auto r = (*index)->SearchById(items[0].id, o);
  ASSERT_TRUE(r.ok()) << r.status();
  for (const SearchResult& x : *r) EXPECT_TRUE(std::isfinite(x.d)) << x.id;
  auto q = (*index)->Search(items[7].descriptor, o);
  ASSERT_TRUE(q.ok()) << q.status();
  for (const SearchResult& x : *q) EXPECT_TRUE(std::isfinite(x.d)) << x.id;
}

TEST(ContextSearchTest, BadOptionsAreNamed) {
  DescriptorGenerator gen(9);
  auto index = Index::Create(NewMemoryStore(), TestOptions());
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(gen.Records(0, 20)).ok());
  SearchOptions o;
  o.context_k = -1;
  auto r = (*index)->SearchById("m0000001", o);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("context_k = -1"), std::string::npos);
  o.context_k = 1001;
  EXPECT_EQ((*index)->SearchById("m0000001", o).status().code(),
            absl::StatusCode::kInvalidArgument);
  o.context_k = 5;
  o.component = Component::kLocal;
  r = (*index)->SearchById("m0000001", o);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("hybrid"), std::string::npos);
  o.component = Component::kHybrid;
  o.normalisation = Normalisation::kPerQuery;
  EXPECT_EQ((*index)->SearchById("m0000001", o).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ContextSearchTest, WithThePrefilterFindsTheExactTopResults) {
  DescriptorGenerator gen(10, /*clusters=*/20);
  const std::vector<DescriptorRecord> items = gen.Records(0, 3000);
  const std::unique_ptr<Index> index = PrefilteredIndex(items);
  ASSERT_NE(index, nullptr);
  size_t hits = 0, total = 0;
  for (size_t i = 0; i < items.size(); i += 150) {
    SearchOptions o = ContextualTop10();
    auto approx = index->SearchById(items[i].id, o);
    o.exact = true;
    auto exact = index->SearchById(items[i].id, o);
    ASSERT_TRUE(approx.ok() && exact.ok());
    for (const SearchResult& e : *exact) {
      ++total;
      for (const SearchResult& a : *approx) hits += a.id == e.id;
    }
  }
  EXPECT_GE(static_cast<double>(hits) / total, 0.9);
}

// The radii are computed in an order that follows neighbours, per thread
// (search/neighbour_walk.h): with the pre-filter's searches, one thread and
// three (a different order, chunks read in turns) give the same radii, so
// the same contextual results to the bit.
TEST(ContextSearchTest, RadiiWithThePrefilterDoNotDependOnThreadsOrOrder) {
  DescriptorGenerator gen(10, /*clusters=*/20);
  const std::vector<DescriptorRecord> items = gen.Records(0, 3000);
  std::vector<std::vector<SearchResult>> results[2];
  for (int t = 0; t < 2; ++t) {
    IndexOptions o = TestOptions(1000);
    o.context_threads = t == 0 ? 1 : 3;
    o.context_sync_max_items = 100;  // the chunked computation
    const std::unique_ptr<Index> index = PrefilteredIndex(items, o);
    ASSERT_NE(index, nullptr);
    for (size_t i = 0; i < items.size(); i += 97) {
      auto got = index->SearchById(items[i].id, ContextualTop10());
      ASSERT_TRUE(got.ok()) << got.status();
      results[t].push_back(*std::move(got));
    }
    EXPECT_EQ(index->Stats().context_radii, items.size());
  }
  ASSERT_EQ(results[0].size(), results[1].size());
  for (size_t q = 0; q < results[0].size(); ++q) {
    ASSERT_EQ(results[0][q].size(), 10u);
    ASSERT_EQ(results[1][q].size(), 10u);
    for (size_t r = 0; r < 10; ++r) {
      EXPECT_EQ(results[0][q][r].id, results[1][q][r].id) << q << " " << r;
      EXPECT_EQ(results[0][q][r].d, results[1][q][r].d) << q << " " << r;
    }
  }
}

// Contextual ranking proposes in its own order (index/context_weights.h):
// sparse neighbourhoods lift items from far down the plain order, beyond
// what plain proposals hold. Here the pre-filter proposes 20 items
// (candidate_factor 1 of k + context_k), and the exact contextual top 10
// holds many items from beyond the plain top 40.
TEST(ContextSearchTest, ProposalsReachItemsLiftedFromDeepInThePlainOrder) {
  // Dense and sparse items around the same centres.
  DescriptorGenerator dense(31, /*clusters=*/10, 0.02f);
  DescriptorGenerator sparse(31, /*clusters=*/10, 0.12f);
  std::vector<DescriptorRecord> items;
  for (size_t i = 0; i < 3000; ++i) {
    items.push_back(i % 5 == 0 ? sparse.Record(i) : dense.Record(i));
  }
  const std::unique_ptr<Index> index = PrefilteredIndex(items);
  ASSERT_NE(index, nullptr);
  size_t lifted = 0, lifted_found = 0, hits = 0, total = 0;
  // |approximate / exact - 1| of the scores of the results found: the query's
  // radius comes from a search of its own (ranker.cc).
  std::vector<double> score_error;
  for (size_t i = 0; i < items.size(); i += 60) {
    SearchOptions plain;
    plain.k = 40;
    plain.exact = true;
    plain.weight_local = 0.8;
    auto plain_top = index->SearchById(items[i].id, plain);
    SearchOptions o;
    o.k = 10;
    o.context_k = 10;
    o.weight_local = 0.8;
    o.candidate_factor = 1;
    auto approx = index->SearchById(items[i].id, o);
    o.exact = true;
    auto exact = index->SearchById(items[i].id, o);
    ASSERT_TRUE(plain_top.ok() && approx.ok() && exact.ok());
    for (const SearchResult& e : *exact) {
      const bool deep =
          std::none_of(plain_top->begin(), plain_top->end(),
                       [&](const SearchResult& p) { return p.id == e.id; });
      bool found = false;
      for (const SearchResult& a : *approx) {
        if (a.id != e.id) continue;
        found = true;
        // The query itself scores 0 in both (no ratio to take).
        if (e.d == 0) {
          EXPECT_EQ(a.d, 0);
        } else {
          score_error.push_back(std::abs(a.d / e.d - 1));
        }
      }
      ++total;
      hits += found;
      lifted += deep;
      lifted_found += deep && found;
    }
  }
  // The set lifts items from deep in the plain order, and they are found.
  ASSERT_GT(lifted, total / 10);
  EXPECT_GE(static_cast<double>(lifted_found) / lifted, 0.8)
      << lifted_found << " of " << lifted;
  EXPECT_GE(static_cast<double>(hits) / total, 0.8);
  ASSERT_FALSE(score_error.empty());
  std::sort(score_error.begin(), score_error.end());
  EXPECT_LT(score_error[score_error.size() / 2], 0.01);
  EXPECT_LT(score_error.back(), 0.05);
}

TEST(ContextSearchTest, LargeSetsRefreshInTheBackground) {
  DescriptorGenerator gen(13, /*clusters=*/4);
  std::vector<DescriptorRecord> items = gen.Records(0, 150);
  IndexOptions options = TestOptions();
  options.backend.background_rebuild = true;
  options.context_sync_max_items = 50;  // 150 items refresh in the background
  auto index = Index::Create(NewMemoryStore(), options);
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(items).ok());
  // No radii yet: each candidate's is computed on the fly, so the first
  // searches are already exact; then the refreshed radii give the same.
  ExpectContextualEqualsBruteForce(**index, items, 10, 0.8);
  IndexTesting::WaitForContext(**index);
  EXPECT_EQ((*index)->Stats().context_radii, 150u);
  ExpectContextualEqualsBruteForce(**index, items, 10, 0.8);
  std::vector<DescriptorRecord> more = gen.Records(150, 50);
  ASSERT_TRUE((*index)->Upsert(more).ok());
  items.insert(items.end(), more.begin(), more.end());
  SearchOptions o;
  o.context_k = 10;
  ASSERT_TRUE((*index)->SearchById(items[0].id, o).ok());  // finds them stale
  IndexTesting::WaitForContext(**index);
  EXPECT_EQ((*index)->Stats().context_radii, 200u);
  ExpectContextualEqualsBruteForce(**index, items, 10, 0.8);
}

// An index of `items` above the synchronous limit (its radii computed whole
// once, then updated in the background), after its first contextual search
// (k 10, w 0.8) and the radii it started; null on failure.
std::unique_ptr<Index> IndexWithUpdatedRadii(
    const std::vector<DescriptorRecord>& items) {
  IndexOptions options = TestOptions();
  options.backend.background_rebuild = true;
  options.context_sync_max_items = 50;
  auto index = Index::Create(NewMemoryStore(), options);
  if (!index.ok() || !(*index)->Upsert(items).ok()) return nullptr;
  SearchOptions o;
  o.context_k = 10;
  o.weight_local = 0.8;
  if (!(*index)->SearchById(items[0].id, o).ok()) return nullptr;
  IndexTesting::WaitForContext(**index);
  return *std::move(index);
}

// Above context_sync_max_items, radii are computed whole once and then each
// write updates only what it changes (search/context_cache.h). Without a
// pre-filter every row is a candidate, so the updates are exact: after
// inserts, replacements and deletes the ranking still equals the brute
// force, with no second whole computation.
TEST(ContextSearchTest, WritesUpdateOnlyTheRadiiTheyChange) {
  DescriptorGenerator gen(21, /*clusters=*/4);
  std::vector<DescriptorRecord> items = gen.Records(0, 150);
  // Two extremes fix the normalisers: no later pair is farther apart, so
  // the writes below leave them (and the radii's distances) as they are.
  items[0].descriptor.g.assign(testing::kG, 0.0f);
  items[0].descriptor.l.assign(testing::kL, 0.0f);
  items[1].descriptor.g.assign(testing::kG, 3.0f);
  items[1].descriptor.l.assign(testing::kL, 1.0f);
  std::unique_ptr<Index> index = IndexWithUpdatedRadii(items);
  ASSERT_NE(index, nullptr);
  const Normalisers before = index->Stats().normalisers;
  ExpectContextualEqualsBruteForce(*index, items, 10, 0.8);

  auto expect_updated = [&](size_t count) {
    IndexTesting::WaitForContext(*index);
    const IndexStats stats = index->Stats();
    EXPECT_EQ(stats.context_radii, count);
    EXPECT_EQ(stats.context_pending_writes, 0u);
    EXPECT_FALSE(stats.context_recomputing);
    EXPECT_FALSE(stats.context_normalisers_differ);
    EXPECT_EQ(stats.context_recomputations, 1u);  // the first, only
    EXPECT_EQ(stats.normalisers.m_g, before.m_g);
    EXPECT_EQ(stats.normalisers.m_l, before.m_l);
    ExpectContextualEqualsBruteForce(*index, items, 10, 0.8);
  };
  std::vector<DescriptorRecord> more = gen.Records(150, 30);
  ASSERT_TRUE(index->Upsert(more).ok());
  items.insert(items.end(), more.begin(), more.end());
  {
    SCOPED_TRACE("inserted");
    expect_updated(180);
  }
  std::vector<DescriptorRecord> replaced;
  for (size_t i = 20; i < 30; ++i) {
    items[i].descriptor = gen.Next();
    replaced.push_back(items[i]);
  }
  ASSERT_TRUE(index->Upsert(replaced).ok());
  {
    SCOPED_TRACE("replaced");
    expect_updated(180);
  }
  std::vector<std::string> gone;
  for (size_t i = 160; i < 180; ++i) gone.push_back(items[i].id);
  ASSERT_TRUE(index->Delete(gone).ok());
  items.resize(160);
  {
    SCOPED_TRACE("deleted");
    expect_updated(160);
  }
}

// Writes that move the normalisers change every distance: the radii are
// recomputed whole, and say so meanwhile.
TEST(ContextSearchTest, NewNormalisersRecomputeTheRadiiWhole) {
  DescriptorGenerator gen(22, /*clusters=*/4);
  std::vector<DescriptorRecord> items = gen.Records(0, 120);
  std::unique_ptr<Index> index = IndexWithUpdatedRadii(items);
  ASSERT_NE(index, nullptr);
  ASSERT_EQ(index->Stats().context_recomputations, 1u);
  // Farther from everything than any pair so far.
  DescriptorRecord far = gen.Record(120);
  far.descriptor.g.assign(testing::kG, 5.0f);
  far.descriptor.l.assign(testing::kL, 2.0f);
  ASSERT_TRUE(index->Upsert({far}).ok());
  items.push_back(far);
  SearchOptions o;
  o.context_k = 10;
  o.weight_local = 0.8;
  ASSERT_TRUE(index->SearchById(items[0].id, o).ok());  // sees them differ
  IndexTesting::WaitForContext(*index);
  const IndexStats stats = index->Stats();
  EXPECT_EQ(stats.context_recomputations, 2u);
  EXPECT_EQ(stats.context_radii, 121u);
  ExpectContextualEqualsBruteForce(*index, items, 10, 0.8);
}

// Searches that find the radii missing while their whole computation runs
// rank without them and do not queue another.
TEST(ContextSearchTest, SearchesDuringAWholeRecomputationDoNotRepeatIt) {
  DescriptorGenerator gen(23, /*clusters=*/4);
  IndexOptions options = TestOptions();
  options.backend.background_rebuild = true;
  options.context_sync_max_items = 10;
  auto index = Index::Create(NewMemoryStore(), options);
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(gen.Records(0, 1500)).ok());
  SearchOptions o;
  o.k = 5;
  o.context_k = 10;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE((*index)->SearchById(testing::IdOf(i), o).ok());
  }
  IndexTesting::WaitForContext(**index);
  const IndexStats stats = (*index)->Stats();
  EXPECT_EQ(stats.context_recomputations, 1u);
  EXPECT_EQ(stats.context_radii, 1500u);
  EXPECT_FALSE(stats.context_recomputing);
}

TEST(ContextSearchTest, ClosingDuringARefreshIsClean) {
  DescriptorGenerator gen(14, /*clusters=*/4);
  IndexOptions options = TestOptions();
  options.backend.background_rebuild = true;
  options.context_sync_max_items = 10;
  auto index = Index::Create(NewMemoryStore(), options);
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(gen.Records(0, 2000)).ok());
  SearchOptions o;
  o.k = 5;
  o.context_k = 20;
  o.candidate_factor = 1;
  ASSERT_TRUE((*index)->SearchById("m0000001", o).ok());
  index->reset();  // the refresh is still running: it must stop and join
}

TEST(ContextSearchTest, SearchesDuringWritesStayConsistent) {
  DescriptorGenerator gen(12, /*clusters=*/5);
  auto index = Index::Create(NewMemoryStore(), TestOptions());
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->Upsert(gen.Records(0, 100)).ok());
  std::atomic<bool> stop{false};
  std::atomic<int> failures{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&, t] {
      DescriptorGenerator qgen(100 + t, 5);
      while (!stop.load()) {
        SearchOptions o;
        o.k = 20;
        o.context_k = 8;
        auto r = (*index)->Search(qgen.Next(), o);
        if (!r.ok() || r->size() != 20) {
          ++failures;
          continue;
        }
        for (size_t i = 1; i < r->size(); ++i) {
          if ((*r)[i].d < (*r)[i - 1].d || !std::isfinite((*r)[i].d)) {
            ++failures;
          }
        }
      }
    });
  }
  for (size_t b = 0; b < 20; ++b) {
    ASSERT_TRUE((*index)->Upsert(gen.Records(100 + b * 10, 10)).ok());
  }
  stop = true;
  for (std::thread& t : readers) t.join();
  EXPECT_EQ(failures.load(), 0);
}

}  // namespace
}  // namespace radish::index
