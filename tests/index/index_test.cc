#include "index/index.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using testing::DescriptorGenerator;
using testing::kG;
using testing::kL;

IndexOptions TestOptions() {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.backend.prefilter_min_items = 500;
  o.normaliser.exact_limit = 300;
  return o;
}

std::unique_ptr<Index> MemoryIndex(IndexOptions o = TestOptions()) {
  auto index = Index::Create(NewMemoryStore(), o);
  EXPECT_TRUE(index.ok()) << index.status();
  return *std::move(index);
}

// The reference: every stored record scored with metric.h, sorted by
// (score, id).
std::vector<SearchResult> BruteForce(const std::vector<DescriptorRecord>& items,
                                     const Descriptor& q, Component c,
                                     Normalisers m, bool per_query, size_t k) {
  std::vector<float> qr = testing::RowOf(q);
  std::vector<SearchResult> all;
  for (const auto& r : items) {
    std::vector<float> row = testing::RowOf(r.descriptor);
    ComponentDistances d = RowDistances(qr.data(), row.data(), kG, kL);
    all.push_back({r.id, 0, d.d_g, d.d_l});
  }
  if (per_query) {
    m = {0, 0};
    for (const auto& s : all) {
      m.m_g = std::max(m.m_g, s.d_g);
      m.m_l = std::max(m.m_l, s.d_l);
    }
  }
  for (auto& s : all) s.d = Score(c, {s.d_g, s.d_l}, m);
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return a.d < b.d || (a.d == b.d && a.id < b.id);
  });
  all.resize(std::min(all.size(), k));
  return all;
}

void ExpectSameRanking(const std::vector<SearchResult>& got,
                       const std::vector<SearchResult>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].id, want[i].id) << "rank " << i;
    EXPECT_EQ(got[i].d, want[i].d) << "rank " << i;
    EXPECT_EQ(got[i].d_g, want[i].d_g) << "rank " << i;
    EXPECT_EQ(got[i].d_l, want[i].d_l) << "rank " << i;
  }
}

TEST(Index, ExactSearchEqualsBruteForceRanking) {
  auto index = MemoryIndex();
  DescriptorGenerator gen(21, 6, 0.1f);
  std::vector<DescriptorRecord> items = gen.Records(0, 700);
  // Exact duplicates under other ids: ties must be broken by id.
  for (int i = 0; i < 20; ++i) {
    DescriptorRecord dup = items[i * 3];
    dup.id = absl::StrCat("dup", i);
    items.push_back(dup);
  }
  for (size_t i = 0; i < items.size(); i += 250) {
    std::vector<DescriptorRecord> batch(
        items.begin() + i, items.begin() + std::min(items.size(), i + 250));
    ASSERT_TRUE(index->Upsert(batch).ok());
  }
  const Normalisers m = index->Stats().normalisers;
  for (int qi = 0; qi < 10; ++qi) {
    const Descriptor q = qi % 2 == 0 ? gen.Next() : items[qi * 7].descriptor;
    for (Component c :
         {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
      for (bool per_query : {false, true}) {
        SearchOptions o;
        o.k = 25;
        o.exact = true;
        o.component = c;
        o.normalisation =
            per_query ? Normalisation::kPerQuery : Normalisation::kGlobal;
        auto got = index->Search(q, o);
        ASSERT_TRUE(got.ok()) << got.status();
        SCOPED_TRACE(absl::StrCat("query ", qi, " ", ComponentName(c),
                                  per_query ? " per-query" : " global"));
        ExpectSameRanking(*got, BruteForce(items, q, c, m, per_query, 25));
      }
    }
  }
}

TEST(Index, GlobalNormalisersMatchTheStoredSetExactlyWhenSmall) {
  auto index = MemoryIndex();
  DescriptorGenerator gen(22, 3);
  std::vector<DescriptorRecord> items = gen.Records(0, 200);
  ASSERT_TRUE(index->Upsert(items).ok());
  double mg = 0, ml = 0;
  for (const auto& a : items) {
    for (const auto& b : items) {
      auto ra = testing::RowOf(a.descriptor), rb = testing::RowOf(b.descriptor);
      ComponentDistances d = RowDistances(ra.data(), rb.data(), kG, kL);
      mg = std::max(mg, d.d_g);
      ml = std::max(ml, d.d_l);
    }
  }
  const IndexStats s = index->Stats();
  EXPECT_EQ(s.normalisers.m_g, mg);
  EXPECT_EQ(s.normalisers.m_l, ml);
  EXPECT_FALSE(s.normaliser_approximate);
}

TEST(Index, BadRequestsGetPreciseStatusesAndChangeNothing) {
  auto index = MemoryIndex();
  DescriptorGenerator gen(23);
  ASSERT_TRUE(index->Upsert(gen.Records(0, 20)).ok());
  const IndexStats before = index->Stats();
  const Descriptor q = gen.Next();
  auto code = [](const auto& s) { return s.status().code(); };
  SearchOptions o;
  o.k = 0;
  EXPECT_EQ(code(index->Search(q, o)), absl::StatusCode::kInvalidArgument);
  o.k = -3;
  EXPECT_EQ(code(index->Search(q, o)), absl::StatusCode::kInvalidArgument);
  o.k = 10001;
  auto huge = index->Search(q, o);
  EXPECT_EQ(code(huge), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(huge.status().message().find("10000"), absl::string_view::npos);
  o.k = 5;
  o.candidate_factor = -1;
  auto negative = index->Search(q, o);
  EXPECT_EQ(code(negative), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(negative.status().message().find("0 (the index's)"),
            absl::string_view::npos)
      << negative.status();
  o.candidate_factor = 0;  // the index's
  EXPECT_TRUE(index->Search(q, o).ok());
  o.candidate_factor = 8;
  EXPECT_EQ(code(index->SearchById("nope", o)), absl::StatusCode::kNotFound);
  EXPECT_EQ(code(index->SearchById("", o)), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(index->Get("nope")), absl::StatusCode::kNotFound);
  Descriptor bad = q;
  bad.l.pop_back();
  EXPECT_EQ(code(index->Search(bad, o)), absl::StatusCode::kInvalidArgument);
  bad = q;
  bad.g[3] = std::nanf("");
  EXPECT_EQ(code(index->Search(bad, o)), absl::StatusCode::kInvalidArgument);
  bad = q;
  bad.params = "bin=20,grid=3";
  auto mismatch = index->Search(bad, o);
  EXPECT_EQ(code(mismatch), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(mismatch.status().message().find("bin=20"),
            absl::string_view::npos);

  auto batch = gen.Records(100, 3);
  batch[2].id = batch[0].id;
  EXPECT_EQ(index->Upsert(batch).code(), absl::StatusCode::kInvalidArgument);
  batch = gen.Records(100, 3);
  batch[1].id.clear();
  EXPECT_EQ(index->Upsert(batch).code(), absl::StatusCode::kInvalidArgument);
  batch = gen.Records(100, 3);
  batch[2].descriptor.g.push_back(0.5f);
  EXPECT_EQ(index->Upsert(batch).code(), absl::StatusCode::kInvalidArgument);
  batch = gen.Records(100, 3);
  batch[1].descriptor.l[0] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(index->Upsert(batch).code(), absl::StatusCode::kInvalidArgument);
  batch = gen.Records(100, 3);
  batch[2].descriptor.version = "radish-rd/9";
  EXPECT_EQ(index->Upsert(batch).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(index->Delete({testing::IdOf(1), "nope"}).code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(index->Delete({testing::IdOf(1), testing::IdOf(1)}).code(),
            absl::StatusCode::kInvalidArgument);

  const IndexStats after = index->Stats();
  EXPECT_EQ(after.count, before.count);
  EXPECT_EQ(after.normalisers.m_g, before.normalisers.m_g);
  EXPECT_EQ(after.normalisers.m_l, before.normalisers.m_l);
  EXPECT_EQ(after.backend.store.last_sequence,
            before.backend.store.last_sequence);
  EXPECT_TRUE(index->Get(testing::IdOf(1)).ok());
  EXPECT_EQ(code(index->Get(testing::IdOf(100))), absl::StatusCode::kNotFound);
}

TEST(Index, UpsertReplacesAndDeleteRemoves) {
  auto index = MemoryIndex();
  DescriptorGenerator gen(24);
  ASSERT_TRUE(index->Upsert(gen.Records(0, 50)).ok());
  DescriptorRecord moved = gen.Record(7);
  moved.metadata = "new";
  ASSERT_TRUE(index->Upsert({moved}).ok());
  auto got = index->Get(moved.id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->descriptor.g, moved.descriptor.g);
  EXPECT_EQ(got->metadata, "new");
  EXPECT_TRUE(index->Stats().normaliser_stale);
  SearchOptions o;
  o.k = 1;
  auto top = index->Search(moved.descriptor, o);
  ASSERT_TRUE(top.ok());
  EXPECT_EQ((*top)[0].id, moved.id);
  EXPECT_EQ((*top)[0].d, 0);
  ASSERT_TRUE(index->Delete({moved.id}).ok());
  EXPECT_EQ(index->Stats().count, 49u);
  o.k = 49;
  auto all = index->Search(moved.descriptor, o);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 49u);
  for (const auto& r : *all) EXPECT_NE(r.id, moved.id);
  ASSERT_TRUE(index->RecomputeNormalisers().ok());
  EXPECT_FALSE(index->Stats().normaliser_stale);
}

TEST(Index, PrefilteredSearchReturnsItemsWrittenAfterTheBuild) {
  IndexOptions o = TestOptions();
  o.backend.rebuild_min_pending =
      1000000;  // never rebuild after the first build
  auto index = MemoryIndex(o);
  DescriptorGenerator gen(25, 10);
  ASSERT_TRUE(index->Upsert(gen.Records(0, 1000)).ok());
  ASSERT_EQ(index->Stats().backend.prefilter_items, 1000u);
  auto late = gen.Records(5000, 30);
  ASSERT_TRUE(index->Upsert(late).ok());
  EXPECT_EQ(index->Stats().backend.pending_items, 30u);
  SearchOptions so;
  so.k = 1;
  for (const auto& r : late) {
    auto top = index->SearchById(r.id, so);
    ASSERT_TRUE(top.ok());
    EXPECT_EQ((*top)[0].id, r.id);
  }
  // A replaced item is found at its new place, never at its old one.
  DescriptorRecord moved = late[0];
  moved.id = testing::IdOf(3);
  ASSERT_TRUE(index->Upsert({moved}).ok());
  auto top = index->Search(moved.descriptor, {.k = 2});
  ASSERT_TRUE(top.ok());
  EXPECT_EQ((*top)[0].d, 0);
  EXPECT_EQ((*top)[1].d, 0);
}

TEST(Index, ReopenRecoversItemsNormalisersAndSearches) {
  const std::string dir =
      (fs::temp_directory_path() / absl::StrCat("radish-index-", ::getpid()))
          .string();
  fs::remove_all(dir);
  DescriptorGenerator gen(26, 4);
  std::vector<SearchResult> before;
  IndexStats stats_before;
  const Descriptor q = gen.Next();
  {
    auto index = Index::Open(dir, TestOptions());
    ASSERT_TRUE(index.ok()) << index.status();
    for (int b = 0; b < 4; ++b) {
      ASSERT_TRUE((*index)->Upsert(gen.Records(b * 200, 200)).ok());
    }
    ASSERT_TRUE((*index)->Delete({testing::IdOf(5)}).ok());
    stats_before = (*index)->Stats();
    ASSERT_TRUE(stats_before.normaliser_approximate);
    before = *(*index)->Search(q, {.k = 20, .exact = true});
  }
  auto index = Index::Open(dir, TestOptions());
  ASSERT_TRUE(index.ok()) << index.status();
  const IndexStats s = (*index)->Stats();
  EXPECT_EQ(s.count, 799u);
  EXPECT_EQ(s.normalisers.m_g, stats_before.normalisers.m_g);
  EXPECT_EQ(s.normalisers.m_l, stats_before.normalisers.m_l);
  EXPECT_EQ(s.normaliser_anchors, stats_before.normaliser_anchors);
  EXPECT_TRUE(s.normaliser_stale);
  EXPECT_EQ(s.identity->version, testing::kVersion);
  ExpectSameRanking(*(*index)->Search(q, {.k = 20, .exact = true}), before);
  fs::remove_all(dir);
}

// LocalBackendOptions::on_load: one pass over the store serves the index
// and whoever else keeps something per record (the service's tags).
TEST(Index, OnLoadSeesEveryStoredRecordOnceWithItsMetadata) {
  auto store = NewMemoryStore();
  DescriptorGenerator gen(28);
  std::vector<DescriptorRecord> records = gen.Records(0, 50);
  ASSERT_TRUE(store->Put(records).ok());
  ASSERT_TRUE(store->Delete({testing::IdOf(7)}).ok());
  std::map<std::string, std::string> seen;
  IndexOptions o = TestOptions();
  o.backend.on_load = [&](const DescriptorRecord& r) {
    EXPECT_TRUE(seen.emplace(r.id, r.metadata).second) << r.id;
  };
  auto index = Index::Create(std::move(store), o);
  ASSERT_TRUE(index.ok()) << index.status();
  EXPECT_EQ(seen.size(), 49u);
  EXPECT_EQ(seen.count(testing::IdOf(7)), 0u);
  EXPECT_EQ(seen[testing::IdOf(3)], records[3].metadata);
  // Writes after the load are not reported.
  ASSERT_TRUE((*index)->Upsert(gen.Records(100, 1)).ok());
  EXPECT_EQ(seen.size(), 49u);
}

TEST(Index, EmptyIndexAnswersWithNoResults) {
  auto index = MemoryIndex();
  DescriptorGenerator gen(27);
  auto r = index->Search(gen.Next(), {});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->empty());
  EXPECT_EQ(index->Stats().count, 0u);
}

// What a search leaves at 0 is the index's effort for its ranking:
// contextual ranking looks further than plain ranking.
TEST(Index, DefaultEffortDependsOnTheRanking) {
  IndexOptions io;
  SearchOptions plain;
  const SearchOptions p = WithDefaultEffort(plain, io);
  EXPECT_EQ(p.candidate_factor, io.candidate_factor);
  EXPECT_EQ(p.checks, 0);  // the pre-filter's own
  SearchOptions contextual;
  contextual.context_k = 20;
  const SearchOptions c = WithDefaultEffort(contextual, io);
  EXPECT_EQ(c.candidate_factor, io.contextual_candidate_factor);
  EXPECT_EQ(c.checks, io.contextual_checks);
  EXPECT_GT(io.contextual_candidate_factor, io.candidate_factor);
  // What the caller sets stays.
  contextual.candidate_factor = 3;
  contextual.checks = 99;
  const SearchOptions set = WithDefaultEffort(contextual, io);
  EXPECT_EQ(set.candidate_factor, 3);
  EXPECT_EQ(set.checks, 99);
}

}  // namespace
}  // namespace radish::index
