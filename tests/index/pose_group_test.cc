// Record pose groups (IndexOptions::pose_permutations): with a group of row
// permutations for the locked identity, every search (by descriptor, by
// several poses, by id) and every context radius ranks an item by the
// minimum over the group of the posed query against the stored canonical
// row. Checked against brute-force references computed here with metric.h's
// RowDistances, over a synthetic group on small rows (G = 6, L = 8).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "index/search/context.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::IdOf;

constexpr size_t kG = 6;
constexpr size_t kL = 8;
constexpr size_t kDim = kG + kL;
constexpr char kVersion[] = "radish-posetest/1";
constexpr char kParams[] = "blocks=2";

using Perm = std::vector<uint32_t>;
using Perms = std::vector<Perm>;
using Row = std::vector<float>;

// Cyclic shifts of 2-value blocks: G's 3 blocks shifted by a, L's 4 blocks
// by b, for every (a, b): the group Z3 x Z4 (12 permutations), identity
// first.
Perms BlockShifts() {
  Perms out;
  for (uint32_t a = 0; a < 3; ++a) {
    for (uint32_t b = 0; b < 4; ++b) {
      Perm p(kDim);
      for (uint32_t i = 0; i < kG; ++i) p[i] = ((i / 2 + a) % 3) * 2 + i % 2;
      for (uint32_t i = 0; i < kL; ++i) {
        p[kG + i] = kG + ((i / 2 + b) % 4) * 2 + i % 2;
      }
      out.push_back(std::move(p));
    }
  }
  return out;
}

Perm Identity(size_t n = kDim) {
  Perm p(n);
  for (size_t i = 0; i < n; ++i) p[i] = static_cast<uint32_t>(i);
  return p;
}

// posed[i] = row[p[i]], as the index poses a query.
Row Apply(const Perm& p, const Row& row) {
  Row out(p.size());
  for (size_t i = 0; i < p.size(); ++i) out[i] = row[p[i]];
  return out;
}

Descriptor DescriptorOf(const Row& row) {
  return {kVersion, kParams, Row(row.begin(), row.begin() + kG),
          Row(row.begin() + kG, row.end())};
}

DescriptorIdentity TestIdentity() {
  return {kVersion, kParams, kG, kL, DistanceMetric::kMeanL1};
}

Row RandomRow(std::mt19937_64& rng) {
  std::uniform_real_distribution<float> u01(0, 1);
  Row row(kDim);
  for (size_t i = 0; i < kG; ++i) row[i] = u01(rng);
  for (size_t i = kG; i < kDim; ++i) row[i] = 0.2f * u01(rng) * u01(rng);
  return row;
}

// n random records; a few are exact copies of earlier ones (ties by id).
std::vector<DescriptorRecord> RandomRecords(uint64_t seed, size_t n,
                                            size_t first = 0) {
  std::mt19937_64 rng(seed);
  std::vector<DescriptorRecord> out;
  for (size_t i = first; i < first + n; ++i) {
    Row row = RandomRow(rng);
    if (i >= first + 10 && i % 37 == 0) {
      row = testing::RowOf(out[i - first - 7].descriptor);
    }
    out.push_back({IdOf(i), DescriptorOf(row), "meta"});
  }
  return out;
}

// Records that are copies of others (to keep out of "first at 0" checks).
std::set<size_t> CopyIndices(const std::vector<DescriptorRecord>& items) {
  std::set<size_t> copies;
  for (size_t i = 0; i < items.size(); ++i) {
    for (size_t j = 0; j < items.size(); ++j) {
      if (i != j && testing::RowOf(items[i].descriptor) ==
                        testing::RowOf(items[j].descriptor)) {
        copies.insert(i);
      }
    }
  }
  return copies;
}

// Counts calls of the pose function and remembers the identity asked for.
struct PoseCalls {
  std::atomic<int> calls{0};
  std::optional<DescriptorIdentity> last;  // written under the index's lock
};

IndexOptions Options(size_t prefilter_min_items = 100000) {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.backend.prefilter_min_items = prefilter_min_items;
  o.normaliser.exact_limit = 3000;  // exact global normalisers
  return o;
}

IndexOptions WithGroup(IndexOptions o, PoseCalls* calls = nullptr) {
  o.pose_permutations = [calls](const DescriptorIdentity& id) -> Perms {
    if (calls != nullptr) {
      ++calls->calls;
      calls->last = id;
    }
    if (id != TestIdentity()) return {};
    return BlockShifts();
  };
  return o;
}

std::unique_ptr<Index> Filled(const IndexOptions& o,
                              const std::vector<DescriptorRecord>& items) {
  auto index = Index::Create(NewMemoryStore(), o);
  EXPECT_TRUE(index.ok()) << index.status();
  EXPECT_TRUE((*index)->Upsert(items).ok());
  return *std::move(index);
}

// The largest pair distance of the canonical (un-posed) rows.
Normalisers BruteNormalisers(const std::vector<DescriptorRecord>& items) {
  Normalisers m{0, 0};
  for (size_t i = 0; i < items.size(); ++i) {
    const Row a = testing::RowOf(items[i].descriptor);
    for (size_t j = i + 1; j < items.size(); ++j) {
      const Row b = testing::RowOf(items[j].descriptor);
      const ComponentDistances d = RowDistances(a.data(), b.data(), kG, kL);
      m.m_g = std::max(m.m_g, d.d_g);
      m.m_l = std::max(m.m_l, d.d_l);
    }
  }
  return m;
}

double Hybrid(const ComponentDistances& d, const Normalisers& m, double w) {
  if (w == 0.5) return Score(Component::kHybrid, d, m);
  return 2 * ((1 - w) * d.d_g / m.m_g + w * d.d_l / m.m_l);
}

// Every query row in every pose of `perms`, query-major.
std::vector<Row> Posed(const std::vector<Row>& queries, const Perms& perms) {
  std::vector<Row> out;
  for (const Row& q : queries) {
    for (const Perm& p : perms) out.push_back(Apply(p, q));
  }
  return out;
}

// The minimum over `posed` of the hybrid distance to `x`, with the first
// minimising pose's raw distances.
SearchResult PoseMin(const std::vector<Row>& posed, const Row& x,
                     const Normalisers& m, double w) {
  SearchResult best{"", std::numeric_limits<double>::infinity()};
  for (const Row& q : posed) {
    const ComponentDistances d = RowDistances(q.data(), x.data(), kG, kL);
    const double s = Hybrid(d, m, w);
    if (s < best.d) best = {"", s, d.d_g, d.d_l};
  }
  return best;
}

void SortByScoreThenId(std::vector<SearchResult>& v) {
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    return a.d < b.d || (a.d == b.d && a.id < b.id);
  });
}

// The reference ranking: every item by its pose-min distance to `queries`
// (each in every pose of `perms`); per_query takes M over every posed query
// and item (PosesPerQueryTopK).
std::vector<SearchResult> BruteForce(const std::vector<DescriptorRecord>& items,
                                     const std::vector<Row>& queries,
                                     const Perms& perms, Normalisers m,
                                     double w, size_t k,
                                     bool per_query = false) {
  const std::vector<Row> posed = Posed(queries, perms);
  if (per_query) {
    m = {0, 0};
    for (const Row& q : posed) {
      for (const DescriptorRecord& r : items) {
        const Row x = testing::RowOf(r.descriptor);
        const ComponentDistances d = RowDistances(q.data(), x.data(), kG, kL);
        m.m_g = std::max(m.m_g, d.d_g);
        m.m_l = std::max(m.m_l, d.d_l);
      }
    }
  }
  std::vector<SearchResult> all;
  for (const DescriptorRecord& r : items) {
    SearchResult s = PoseMin(posed, testing::RowOf(r.descriptor), m, w);
    s.id = r.id;
    all.push_back(s);
  }
  SortByScoreThenId(all);
  all.resize(std::min(all.size(), k));
  return all;
}

void ExpectNear(double got, double want) {
  EXPECT_NEAR(got, want, 1e-9 * std::max(std::abs(want), 1e-300));
}

void ExpectMatches(const std::vector<SearchResult>& got,
                   const std::vector<SearchResult>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "rank " << i);
    EXPECT_EQ(got[i].id, want[i].id);
    ExpectNear(got[i].d, want[i].d);
    ExpectNear(got[i].d_g, want[i].d_g);
    ExpectNear(got[i].d_l, want[i].d_l);
  }
}

void ExpectIdentical(const std::vector<SearchResult>& got,
                     const std::vector<SearchResult>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "rank " << i);
    EXPECT_EQ(got[i].id, want[i].id);
    EXPECT_EQ(got[i].d, want[i].d);
    EXPECT_EQ(got[i].d_g, want[i].d_g);
    EXPECT_EQ(got[i].d_l, want[i].d_l);
  }
}

TEST(PoseGroupTest, TheSyntheticGroupIsAGroup) {
  const Perms perms = BlockShifts();
  ASSERT_EQ(perms.size(), 12u);
  EXPECT_EQ(perms.front(), Identity());
  const std::set<Perm> all(perms.begin(), perms.end());
  EXPECT_EQ(all.size(), perms.size());
  for (const Perm& p : perms) {
    for (const Perm& q : perms) {
      Perm pq(kDim);
      for (size_t i = 0; i < kDim; ++i) pq[i] = p[q[i]];
      EXPECT_TRUE(all.count(pq));
      // Blocks stay within their component.
      for (size_t i = 0; i < kDim; ++i) EXPECT_EQ(p[i] < kG, i < kG);
    }
  }
}

// 1. Exact search ranks by the minimum over the group.
TEST(PoseGroupTest, ExactSearchEqualsBruteForcePoseMinimum) {
  const std::vector<DescriptorRecord> items = RandomRecords(1, 200);
  PoseCalls calls;
  auto index = Filled(WithGroup(Options(), &calls), items);
  // The normalisers stay those of the canonical rows.
  const Normalisers m = BruteNormalisers(items);
  const Normalisers got_m = index->Stats().normalisers;
  ExpectNear(got_m.m_g, m.m_g);
  ExpectNear(got_m.m_l, m.m_l);
  const Perms perms = BlockShifts();
  std::mt19937_64 rng(101);
  for (int trial = 0; trial < 4; ++trial) {
    const std::vector<Row> queries = {RandomRow(rng), RandomRow(rng)};
    for (double w : {0.5, 0.2, 0.8}) {
      for (bool per_query : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "trial " << trial << " w " << w
                                          << " per_query " << per_query);
        SearchOptions o;
        o.k = 40;
        o.exact = true;
        o.weight_local = w;
        o.normalisation =
            per_query ? Normalisation::kPerQuery : Normalisation::kGlobal;
        auto one = index->Search(DescriptorOf(queries[0]), o);
        ASSERT_TRUE(one.ok()) << one.status();
        ExpectMatches(
            *one, BruteForce(items, {queries[0]}, perms, m, w, 40, per_query));
        auto two =
            index->Search(std::vector<Descriptor>{DescriptorOf(queries[0]),
                                                  DescriptorOf(queries[1])},
                          o);
        ASSERT_TRUE(two.ok()) << two.status();
        ExpectMatches(*two,
                      BruteForce(items, queries, perms, m, w, 40, per_query));
      }
    }
  }
  // And the pose-min ranking is not the plain one (the test could fail).
  SearchOptions o;
  o.k = 40;
  o.exact = true;
  const Row q = RandomRow(rng);
  auto posed = index->Search(DescriptorOf(q), o);
  ASSERT_TRUE(posed.ok());
  const auto plain = BruteForce(items, {q}, {Identity()}, m, 0.5, 40);
  EXPECT_LT(posed->front().d, plain.front().d);
  // Asked for the locked identity, once (PosesOf caches it).
  EXPECT_EQ(calls.calls.load(), 1);
  ASSERT_TRUE(calls.last.has_value());
  EXPECT_EQ(*calls.last, TestIdentity());
}

// 2. A stored record seen in another pose is found at 0 only with the group.
TEST(PoseGroupTest, PosedCopyOfAStoredRecordIsFoundAtZero) {
  const std::vector<DescriptorRecord> items = RandomRecords(2, 200);
  const std::set<size_t> copies = CopyIndices(items);
  auto grouped = Filled(WithGroup(Options(/*prefilter_min_items=*/50)), items);
  auto plain = Filled(Options(/*prefilter_min_items=*/50), items);
  ASSERT_GT(grouped->Stats().backend.prefilter_items, 0u);
  const Perms perms = BlockShifts();
  std::mt19937_64 rng(202);
  size_t checked = 0;
  for (size_t t = 5; t < items.size(); t += 23) {
    if (copies.count(t)) continue;
    const DescriptorRecord& target = items[t];
    for (size_t p = 1; p < perms.size(); p += 4) {
      SCOPED_TRACE(::testing::Message() << target.id << " pose " << p);
      const Descriptor query =
          DescriptorOf(Apply(perms[p], testing::RowOf(target.descriptor)));
      for (bool exact : {true, false}) {
        SCOPED_TRACE(exact ? "exact" : "pre-filter");
        SearchOptions o;
        o.k = 5;
        o.exact = exact;
        auto found = grouped->Search(query, o);
        ASSERT_TRUE(found.ok()) << found.status();
        ASSERT_EQ(found->size(), 5u);
        EXPECT_EQ(found->front().id, target.id);
        EXPECT_EQ(found->front().d, 0);
        EXPECT_EQ(found->front().d_g, 0);
        EXPECT_EQ(found->front().d_l, 0);
        EXPECT_GT((*found)[1].d, 0);
        // Several query poses, the posed copy among them.
        auto multi = grouped->Search(
            std::vector<Descriptor>{DescriptorOf(RandomRow(rng)), query}, o);
        ASSERT_TRUE(multi.ok()) << multi.status();
        EXPECT_EQ(multi->front().id, target.id);
        EXPECT_EQ(multi->front().d, 0);
        // Without the group the copy is just another vector.
        auto alone = plain->Search(query, o);
        ASSERT_TRUE(alone.ok());
        for (const SearchResult& r : *alone) {
          EXPECT_GT(r.d, 0) << r.id;
        }
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 20u);
}

// 3. SearchById is Search with the stored record's descriptor.
TEST(PoseGroupTest, SearchByIdEqualsSearchWithTheStoredDescriptor) {
  const std::vector<DescriptorRecord> items = RandomRecords(3, 200);
  const Normalisers m = BruteNormalisers(items);
  for (size_t min_items : {size_t{100000}, size_t{50}}) {
    auto index = Filled(WithGroup(Options(min_items)), items);
    for (size_t i = 0; i < items.size(); i += 17) {
      for (bool exact : {true, false}) {
        for (double w : {0.5, 0.8}) {
          for (Normalisation n :
               {Normalisation::kGlobal, Normalisation::kPerQuery}) {
            SCOPED_TRACE(::testing::Message()
                         << items[i].id << " min_items " << min_items
                         << " exact " << exact << " w " << w << " per_query "
                         << (n == Normalisation::kPerQuery));
            SearchOptions o;
            o.k = 15;
            o.exact = exact;
            o.weight_local = w;
            o.normalisation = n;
            auto by_id = index->SearchById(items[i].id, o);
            auto by_d = index->Search(items[i].descriptor, o);
            ASSERT_TRUE(by_id.ok() && by_d.ok());
            ExpectIdentical(*by_id, *by_d);
            if (exact) {
              ExpectMatches(
                  *by_id,
                  BruteForce(items, {testing::RowOf(items[i].descriptor)},
                             BlockShifts(), m, w, 15,
                             n == Normalisation::kPerQuery));
            }
          }
        }
      }
    }
  }
}

// 4. The pre-filter proposes in the space of pose-invariant keys
// (search/pose_group.h): on this small set (FLANN checks every point) its
// top 10 at the default candidate factor is the exact one, for queries in
// any pose, and a keyed search agrees with the exact scan bit for bit.
TEST(PoseGroupTest, PrefilterInKeySpaceFindsTheExactTop10InAnyPose) {
  const std::vector<DescriptorRecord> items = RandomRecords(4, 200);
  const std::set<size_t> copies = CopyIndices(items);
  auto index = Filled(WithGroup(Options(/*prefilter_min_items=*/50)), items);
  ASSERT_GT(index->Stats().backend.prefilter_items, 0u);
  ASSERT_EQ(index->Stats().backend.pending_items, 0u);
  const Perms perms = BlockShifts();
  std::mt19937_64 rng(404);
  std::vector<std::vector<Descriptor>> queries;
  for (int i = 0; i < 4; ++i) queries.push_back({DescriptorOf(RandomRow(rng))});
  queries.push_back(
      {DescriptorOf(RandomRow(rng)), DescriptorOf(RandomRow(rng))});
  // Posed copies: their key is the original's.
  for (size_t t : {11, 52, 99, 150}) {
    ASSERT_FALSE(copies.count(t));
    queries.push_back({DescriptorOf(
        Apply(perms[t % 11 + 1], testing::RowOf(items[t].descriptor)))});
  }
  for (int factor : {8, 16}) {
    for (size_t i = 0; i < queries.size(); ++i) {
      SCOPED_TRACE(::testing::Message()
                   << "query " << i << " candidate_factor " << factor);
      SearchOptions o;
      o.k = 10;
      o.candidate_factor = factor;
      auto approx = index->Search(queries[i], o);
      o.exact = true;
      auto exact = index->Search(queries[i], o);
      ASSERT_TRUE(approx.ok() && exact.ok());
      ExpectIdentical(*approx, *exact);
    }
    for (size_t i = 0; i < items.size(); i += 40) {
      SCOPED_TRACE(::testing::Message()
                   << items[i].id << " candidate_factor " << factor);
      SearchOptions o;
      o.k = 10;
      o.candidate_factor = factor;
      auto approx = index->SearchById(items[i].id, o);
      o.exact = true;
      auto exact = index->SearchById(items[i].id, o);
      ASSERT_TRUE(approx.ok() && exact.ok());
      ExpectIdentical(*approx, *exact);
    }
  }
}

// pivot_bits=auto (search/factory.h): a keyed table's pre-filter steers by
// float pivots, a plain table's by byte codes; a value given is kept. Stats
// shows the spec as built.
TEST(PoseGroupTest, AnAutomaticPivotCodingFollowsTheTable) {
  const std::vector<DescriptorRecord> items = RandomRecords(9, 120);
  struct Case {
    bool group;
    const char* pivot_bits;
    const char* built;
  };
  for (const Case& c : {Case{true, "auto", "pivot_bits=32"},
                        Case{false, "auto", "pivot_bits=8"},
                        Case{true, "8", "pivot_bits=8"},
                        Case{false, "32", "pivot_bits=32"}}) {
    IndexOptions o = Options(/*prefilter_min_items=*/50);
    o.backend.prefilter = absl::StrCat(
        "flann-hc:branching=8,trees=2,leaf=16,checks=64,pivot_bits=",
        c.pivot_bits);
    auto index = Filled(c.group ? WithGroup(o) : o, items);
    ASSERT_GT(index->Stats().backend.prefilter_items, 0u);
    const std::string spec = index->Stats().backend.prefilter;
    EXPECT_TRUE(absl::EndsWith(spec, c.built))
        << spec << " group " << c.group << " pivot_bits " << c.pivot_bits;
  }
}

// The contextual reference (search/context.h): r(x) the mean of the k
// smallest pose-min distances of x to the other stored items (at least
// kMinContextRadius; 1 with none), items ranked by d / sqrt(r_q r_x), ties
// by id.
class ContextReference {
 public:
  ContextReference(const std::vector<DescriptorRecord>& items,
                   const Perms& perms, const Normalisers& m, double w, size_t k)
      : items_(items), perms_(perms), m_(m), w_(w), k_(k) {
    for (size_t i = 0; i < items.size(); ++i) {
      const std::vector<SearchResult> d =
          Distances({testing::RowOf(items[i].descriptor)});
      std::vector<double> others;
      for (size_t j = 0; j < d.size(); ++j) {
        if (j != i) others.push_back(d[j].d);
      }
      radii_.push_back(Radius(std::move(others)));
    }
  }

  // The contextual top `n` for query rows `queries`; `self`: the query is
  // that stored item (left out of its own radius).
  std::vector<SearchResult> Rank(const std::vector<Row>& queries,
                                 std::optional<size_t> self, size_t n) const {
    std::vector<SearchResult> d = Distances(queries);
    std::vector<double> others;
    for (size_t j = 0; j < d.size(); ++j) {
      if (!self || j != *self) others.push_back(d[j].d);
    }
    const double rq = Radius(std::move(others));
    for (size_t j = 0; j < d.size(); ++j) {
      d[j].d /= std::sqrt(rq * radii_[j]);
    }
    SortByScoreThenId(d);
    d.resize(std::min(d.size(), n));
    return d;
  }

 private:
  // Every item's pose-min distance to `queries`, in item order.
  std::vector<SearchResult> Distances(const std::vector<Row>& queries) const {
    const std::vector<Row> posed = Posed(queries, perms_);
    std::vector<SearchResult> out;
    for (const DescriptorRecord& r : items_) {
      SearchResult s = PoseMin(posed, testing::RowOf(r.descriptor), m_, w_);
      s.id = r.id;
      out.push_back(s);
    }
    return out;
  }

  double Radius(std::vector<double> others) const {
    if (others.empty()) return 1;
    std::sort(others.begin(), others.end());
    const size_t used = std::min(k_, others.size());
    double sum = 0;
    for (size_t j = 0; j < used; ++j) sum += others[j];
    return std::max(sum / static_cast<double>(used), kMinContextRadius);
  }

  const std::vector<DescriptorRecord>& items_;
  const Perms perms_;
  const Normalisers m_;
  const double w_;
  const size_t k_;
  std::vector<double> radii_;
};

// 5. Contextual ranking takes the pose minimum in every radius too.
TEST(PoseGroupTest, ContextualRankingEqualsBruteForceWithPoseMinimum) {
  const std::vector<DescriptorRecord> items = RandomRecords(5, 200);
  auto index = Filled(WithGroup(Options()), items);
  const Normalisers m = BruteNormalisers(items);
  constexpr size_t kContext = 5;
  std::mt19937_64 rng(505);
  for (double w : {0.5, 0.8}) {
    SCOPED_TRACE(::testing::Message() << "w " << w);
    const ContextReference ref(items, BlockShifts(), m, w, kContext);
    // The plain pose-group reference, to see that the contextual one differs.
    const ContextReference plain_ref(items, {Identity()}, m, w, kContext);
    SearchOptions o;
    o.k = 25;
    o.exact = true;
    o.weight_local = w;
    o.context_k = static_cast<int>(kContext);
    size_t differs_from_plain = 0;
    for (size_t i = 0; i < items.size(); i += 19) {
      SCOPED_TRACE(items[i].id);
      const Row q = testing::RowOf(items[i].descriptor);
      auto by_id = index->SearchById(items[i].id, o);
      ASSERT_TRUE(by_id.ok()) << by_id.status();
      const auto want = ref.Rank({q}, i, 25);
      ExpectMatches(*by_id, want);
      // By descriptor the query's radius keeps the item itself (at 0).
      auto by_d = index->Search(items[i].descriptor, o);
      ASSERT_TRUE(by_d.ok()) << by_d.status();
      ExpectMatches(*by_d, ref.Rank({q}, std::nullopt, 25));
      const auto unposed = plain_ref.Rank({q}, i, 25);
      for (size_t r = 0; r < want.size(); ++r) {
        if (want[r].id != unposed[r].id) {
          ++differs_from_plain;
          break;
        }
      }
    }
    EXPECT_GT(differs_from_plain, 0u);
    for (int trial = 0; trial < 3; ++trial) {
      SCOPED_TRACE(::testing::Message() << "trial " << trial);
      const std::vector<Row> queries = {RandomRow(rng), RandomRow(rng)};
      auto one = index->Search(DescriptorOf(queries[0]), o);
      ASSERT_TRUE(one.ok()) << one.status();
      ExpectMatches(*one, ref.Rank({queries[0]}, std::nullopt, 25));
      auto two =
          index->Search(std::vector<Descriptor>{DescriptorOf(queries[0]),
                                                DescriptorOf(queries[1])},
                        o);
      ASSERT_TRUE(two.ok()) << two.status();
      ExpectMatches(*two, ref.Rank(queries, std::nullopt, 25));
    }
  }
  EXPECT_EQ(index->Stats().context_radii, items.size());
}

// 6. Unusable pose lists leave the plain ranking, bit for bit.
TEST(PoseGroupTest, UnusablePermutationsAreIgnored) {
  const std::vector<DescriptorRecord> items = RandomRecords(6, 200);
  auto plain = Filled(Options(), items);
  Perm out_of_range = Identity();
  out_of_range[3] = kDim;  // indexes past the row
  const std::vector<std::pair<std::string, Perms>> cases = {
      {"empty", {}},
      {"identity only", {Identity()}},
      {"all too short", {Identity(kDim - 1), Identity(kDim - 1)}},
      {"all too long", {Identity(kDim + 1), Identity(kDim + 1)}},
      {"too short (G only)", {Identity(kG), Identity(kG)}},
      {"an index out of range", {Identity(), out_of_range}},
  };
  std::mt19937_64 rng(606);
  const Descriptor q = DescriptorOf(RandomRow(rng));
  const std::vector<Descriptor> qs = {q, DescriptorOf(RandomRow(rng))};
  for (const auto& [name, perms] : cases) {
    SCOPED_TRACE(name);
    IndexOptions o = Options();
    o.pose_permutations = [perms](const DescriptorIdentity&) { return perms; };
    auto index = Filled(o, items);
    for (int context_k : {0, 5}) {
      SCOPED_TRACE(::testing::Message() << "context_k " << context_k);
      SearchOptions s;
      s.k = 30;
      s.exact = true;
      s.context_k = context_k;
      auto a = index->Search(q, s);
      auto b = plain->Search(q, s);
      ASSERT_TRUE(a.ok() && b.ok());
      ExpectIdentical(*a, *b);
      a = index->Search(qs, s);
      b = plain->Search(qs, s);
      ASSERT_TRUE(a.ok() && b.ok());
      ExpectIdentical(*a, *b);
      a = index->SearchById(items[42].id, s);
      b = plain->SearchById(items[42].id, s);
      ASSERT_TRUE(a.ok() && b.ok());
      ExpectIdentical(*a, *b);
    }
  }
}

// 7. Pose-group searches (every kind) while a writer upserts and deletes:
// every answer is complete, sorted, finite and free of repeats.
TEST(PoseGroupTest, ConcurrentSearchesDuringWrites) {
  IndexOptions options = WithGroup(Options(/*prefilter_min_items=*/50));
  options.backend.rebuild_min_pending = 20;  // rebuilds inside the writes too
  auto index = Filled(options, RandomRecords(7, 200));
  std::atomic<bool> stop{false};
  std::atomic<int> bad{0};
  std::atomic<int> searches{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 4; ++t) {
    readers.emplace_back([&, t] {
      std::mt19937_64 rng(700 + t);
      while (!stop.load()) {
        SearchOptions o;
        o.k = 20;
        o.exact = t == 0;
        absl::StatusOr<std::vector<SearchResult>> r;
        switch (t) {
          case 0:
          case 1:
            r = index->Search(DescriptorOf(RandomRow(rng)), o);
            break;
          case 2:
            o.weight_local = 0.7;
            r = index->Search(
                std::vector<Descriptor>{DescriptorOf(RandomRow(rng)),
                                        DescriptorOf(RandomRow(rng))},
                o);
            break;
          default: {
            o.context_k = 5;
            // Ids 0..99 are never deleted.
            r = (rng() % 2 == 0)
                    ? index->SearchById(IdOf(rng() % 100), o)
                    : index->Search(DescriptorOf(RandomRow(rng)), o);
            break;
          }
        }
        ++searches;
        if (!r.ok() || r->size() != 20) {
          ++bad;
          continue;
        }
        std::set<std::string> ids;
        for (size_t i = 0; i < r->size(); ++i) {
          const SearchResult& x = (*r)[i];
          if (!std::isfinite(x.d) || x.d < 0 || !ids.insert(x.id).second ||
              (i > 0 && x.d < (*r)[i - 1].d)) {
            ++bad;
          }
        }
      }
    });
  }
  size_t next = 200;
  for (int round = 0; round < 16; ++round) {
    ASSERT_TRUE(index->Upsert(RandomRecords(800 + round, 10, next)).ok());
    // Replace a few old ones in place, then delete ten written before.
    ASSERT_TRUE(index->Upsert(RandomRecords(900 + round, 3, 100 + round)).ok());
    std::vector<std::string> gone;
    for (size_t i = next - 10; i < next; ++i) gone.push_back(IdOf(i));
    if (round % 2 == 1) {
      ASSERT_TRUE(index->Delete(gone).ok());
    }
    next += 10;
  }
  // Let the readers run a little after the last write too.
  while (searches.load() < 200) std::this_thread::yield();
  stop = true;
  for (std::thread& t : readers) t.join();
  EXPECT_EQ(bad.load(), 0);
}

}  // namespace
}  // namespace radish::index
