// The Index's behaviour over each VectorBackend: the LocalBackend (LogStore,
// RowTable, FLANN) and the ExhaustiveBackend (a stand-in for a remote vector
// engine). Whatever the backend, exact search is brute force, approximate
// search returns exact distances, the normalisers persist, the identity lock
// holds and deletes are seen.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "index/index_testing.h"
#include "tests/index/exhaustive_backend.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using testing::DescriptorGenerator;
using testing::ExhaustiveBackend;
using testing::ExhaustiveEngine;
using testing::kG;
using testing::kL;

enum class BackendKind { kLocal, kExhaustive };

std::string KindName(const ::testing::TestParamInfo<BackendKind>& info) {
  return info.param == BackendKind::kLocal ? "Local" : "Exhaustive";
}

IndexOptions TestOptions() {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.backend.prefilter_min_items = 500;
  o.normaliser.exact_limit = 300;
  return o;
}

class IndexBackendTest : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    std::string name =
        ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(name.begin(), name.end(), '/', '-');
    dir_ = (fs::temp_directory_path() /
            absl::StrCat("radish-index-backend-", ::getpid(), "-", name))
               .string();
    fs::remove_all(dir_);
    engine_ = std::make_shared<ExhaustiveEngine>();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // An index over this test's storage: what an earlier Open wrote is there.
  std::unique_ptr<Index> Open() {
    absl::StatusOr<std::unique_ptr<Index>> index =
        GetParam() == BackendKind::kLocal
            ? Index::Open(dir_, TestOptions())
            : Index::CreateWithBackend(
                  std::make_unique<ExhaustiveBackend>(engine_), TestOptions());
    EXPECT_TRUE(index.ok()) << index.status();
    return index.ok() ? *std::move(index) : nullptr;
  }

  std::string dir_;
  std::shared_ptr<ExhaustiveEngine> engine_;
};

// Every item scored with metric.h under the global normalisers `m`, sorted
// by (score, id).
std::vector<SearchResult> BruteForce(const std::vector<DescriptorRecord>& items,
                                     const Descriptor& q, Component c,
                                     Normalisers m) {
  std::vector<float> qr = testing::RowOf(q);
  std::vector<SearchResult> all;
  for (const auto& r : items) {
    std::vector<float> row = testing::RowOf(r.descriptor);
    ComponentDistances d = RowDistances(qr.data(), row.data(), kG, kL);
    all.push_back({r.id, Score(c, d, m), d.d_g, d.d_l});
  }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return a.d < b.d || (a.d == b.d && a.id < b.id);
  });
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

TEST_P(IndexBackendTest, ExactSearchIsBruteForceAndProposalsAreReranked) {
  auto index = Open();
  ASSERT_NE(index, nullptr);
  DescriptorGenerator gen(61, 6, 0.1f);
  std::vector<DescriptorRecord> items = gen.Records(0, 900);
  for (size_t i = 0; i < items.size(); i += 300) {
    ASSERT_TRUE(
        index->Upsert({items.begin() + i, items.begin() + i + 300}).ok());
  }
  const Normalisers m = index->Stats().normalisers;
  ASSERT_GT(m.m_g, 0);
  ASSERT_GT(m.m_l, 0);
  constexpr int kTop = 20;
  const size_t k = kTop;
  size_t found = 0;
  for (int qi = 0; qi < 12; ++qi) {
    SCOPED_TRACE(absl::StrCat("query ", qi));
    const Descriptor q = qi % 2 == 0 ? gen.Next() : items[qi * 31].descriptor;
    for (Component c :
         {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
      std::vector<SearchResult> want = BruteForce(items, q, c, m);
      want.resize(k);
      auto got = index->Search(q, {.k = kTop, .component = c, .exact = true});
      ASSERT_TRUE(got.ok()) << got.status();
      ExpectSameRanking(*got, want);
    }
    // The proposed path: every result carries its exact distances and the
    // list is ordered; most of the true top k are there.
    std::vector<SearchResult> all = BruteForce(items, q, Component::kHybrid, m);
    auto got = index->Search(q, {.k = kTop});
    ASSERT_TRUE(got.ok()) << got.status();
    ASSERT_EQ(got->size(), k);
    std::set<std::string> truth;
    for (size_t i = 0; i < k; ++i) truth.insert(all[i].id);
    for (size_t i = 0; i < k; ++i) {
      const SearchResult& r = (*got)[i];
      auto it = std::find_if(all.begin(), all.end(),
                             [&](const auto& a) { return a.id == r.id; });
      ASSERT_NE(it, all.end()) << r.id;
      EXPECT_EQ(r.d, it->d);
      EXPECT_EQ(r.d_g, it->d_g);
      if (i > 0) {
        EXPECT_LE((*got)[i - 1].d, r.d);
      }
      found += truth.count(r.id);
    }
    if (GetParam() == BackendKind::kExhaustive) {
      // Brute-force proposals of k * 8 in the scaled space hold the top k.
      all.resize(k);
      ExpectSameRanking(*got, all);
    }
  }
  EXPECT_GE(found, 12 * k * 9 / 10);  // recall@20 >= 0.9
}

TEST_P(IndexBackendTest, NormaliserStateAndItemsSurviveReopen) {
  DescriptorGenerator gen(62, 4);
  const Descriptor q = gen.Next();
  IndexStats before;
  std::vector<SearchResult> results;
  {
    auto index = Open();
    ASSERT_NE(index, nullptr);
    for (int b = 0; b < 4; ++b) {
      ASSERT_TRUE(index->Upsert(gen.Records(b * 200, 200)).ok());
    }
    ASSERT_TRUE(index->Delete({testing::IdOf(5)}).ok());
    before = index->Stats();
    ASSERT_TRUE(before.normaliser_approximate);
    ASSERT_TRUE(before.normaliser_stale);
    results = *index->Search(q, {.k = 20, .exact = true});
  }
  auto index = Open();
  ASSERT_NE(index, nullptr);
  const IndexStats s = index->Stats();
  EXPECT_EQ(s.count, 799u);
  EXPECT_EQ(s.normalisers.m_g, before.normalisers.m_g);
  EXPECT_EQ(s.normalisers.m_l, before.normalisers.m_l);
  EXPECT_EQ(s.normaliser_anchors, before.normaliser_anchors);
  EXPECT_TRUE(s.normaliser_approximate);
  EXPECT_TRUE(s.normaliser_stale);
  ExpectSameRanking(*index->Search(q, {.k = 20, .exact = true}), results);
  // Recomputing clears `stale`, and that too is durable.
  ASSERT_TRUE(index->RecomputeNormalisers().ok());
  const Normalisers recomputed = index->Stats().normalisers;
  EXPECT_LE(recomputed.m_g, before.normalisers.m_g);
  index.reset();
  index = Open();
  ASSERT_NE(index, nullptr);
  EXPECT_FALSE(index->Stats().normaliser_stale);
  EXPECT_EQ(index->Stats().normalisers.m_g, recomputed.m_g);
  EXPECT_EQ(index->Stats().normalisers.m_l, recomputed.m_l);
}

TEST_P(IndexBackendTest, AnotherIdentityIsRefusedEvenAfterEverythingIsDeleted) {
  DescriptorGenerator gen(63);
  {
    auto index = Open();
    ASSERT_NE(index, nullptr);
    ASSERT_TRUE(index->Upsert(gen.Records(0, 10)).ok());
    auto other = gen.Records(100, 2);
    other[1].descriptor.params = "bin=20,grid=3";
    absl::Status s = index->Upsert(other);
    EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition) << s;
    EXPECT_NE(s.message().find("bin=20"), absl::string_view::npos) << s;
    EXPECT_EQ(index->Get(testing::IdOf(100)).status().code(),
              absl::StatusCode::kNotFound);  // all or nothing
    std::vector<std::string> ids;
    for (size_t i = 0; i < 10; ++i) ids.push_back(testing::IdOf(i));
    ASSERT_TRUE(index->Delete(ids).ok());
    EXPECT_EQ(index->Stats().count, 0u);
  }
  auto index = Open();
  ASSERT_NE(index, nullptr);
  ASSERT_TRUE(index->Stats().identity.has_value());
  EXPECT_EQ(index->Stats().identity->version, testing::kVersion);
  Descriptor q = gen.Next();
  q.version = "radish-rd/9";
  EXPECT_EQ(index->Search(q, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  auto batch = gen.Records(200, 1);
  batch[0].descriptor.version = "radish-rd/9";
  EXPECT_EQ(index->Upsert(batch).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_TRUE(index->Upsert(gen.Records(200, 1)).ok());
}

TEST_P(IndexBackendTest, DeletedAndReplacedItemsAreSeenAtOnce) {
  auto index = Open();
  ASSERT_NE(index, nullptr);
  DescriptorGenerator gen(64, 8);
  ASSERT_TRUE(index->Upsert(gen.Records(0, 700)).ok());
  const uint64_t sequence = index->Stats().backend.store.last_sequence;
  EXPECT_EQ(index->Delete({testing::IdOf(3), "nope"}).code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(index->Stats().backend.store.last_sequence, sequence);
  EXPECT_TRUE(index->Get(testing::IdOf(3)).ok());  // nothing was deleted
  std::vector<std::string> gone;
  for (size_t i = 0; i < 700; i += 14) gone.push_back(testing::IdOf(i));
  ASSERT_TRUE(index->Delete(gone).ok());
  EXPECT_EQ(index->Stats().count, 650u);
  for (const std::string& id : gone) {
    EXPECT_EQ(index->Get(id).status().code(), absl::StatusCode::kNotFound);
    EXPECT_EQ(index->SearchById(id, {}).status().code(),
              absl::StatusCode::kNotFound);
  }
  // A replaced item is found at its new place, by id and by descriptor.
  DescriptorRecord moved = gen.Record(1);
  moved.descriptor = gen.Next();
  ASSERT_TRUE(index->Upsert({moved}).ok());
  for (bool exact : {false, true}) {
    auto top = index->SearchById(moved.id, {.k = 650, .exact = exact});
    ASSERT_TRUE(top.ok()) << top.status();
    EXPECT_EQ((*top)[0].id, moved.id);
    EXPECT_EQ((*top)[0].d, 0);
    std::set<std::string> ids;
    for (const SearchResult& r : *top) {
      EXPECT_TRUE(ids.insert(r.id).second) << "twice: " << r.id;
      EXPECT_FALSE(std::count(gone.begin(), gone.end(), r.id)) << r.id;
    }
  }
  auto got = index->Get(moved.id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->descriptor.l, moved.descriptor.l);
}

// One writer, three searchers: every answer is whole (k results, ordered,
// no duplicates, only ids that were written) while batches land.
TEST_P(IndexBackendTest, SearchesDuringWritesSeeWholeBatches) {
  auto index = Open();
  ASSERT_NE(index, nullptr);
  DescriptorGenerator gen(66, 8);
  ASSERT_TRUE(index->Upsert(gen.Records(0, 600)).ok());
  std::mutex mu;  // std, not absl: Debian's absl is not TSan-instrumented
  std::set<std::string> written;
  for (size_t i = 0; i < 600; ++i) written.insert(testing::IdOf(i));
  std::atomic<bool> done{false};
  std::atomic<int> searches{0}, failures{0};
  std::thread writer([&] {
    DescriptorGenerator wgen(67, 8);
    for (int b = 0; b < 10; ++b) {
      auto batch = wgen.Records(1000 + b * 30, 30);
      {
        std::lock_guard<std::mutex> l(mu);
        for (const auto& r : batch) written.insert(r.id);
      }
      if (!index->Upsert(batch).ok()) ++failures;
      if (!index->Delete({testing::IdOf(b)}).ok()) ++failures;
    }
    done = true;
  });
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&, t] {
      DescriptorGenerator qgen(70 + t, 8);
      while (!done || searches < 30) {
        auto r = t == 2
                     ? index->SearchById(testing::IdOf(599), {.k = 12})
                     : index->Search(qgen.Next(), {.k = 12, .exact = t == 1});
        if (!r.ok() || r->size() != 12u) {
          ++failures;
          continue;
        }
        std::set<std::string> seen;
        for (size_t i = 0; i < r->size(); ++i) {
          const SearchResult& s = (*r)[i];
          if (!seen.insert(s.id).second) ++failures;
          if (i > 0 && (*r)[i - 1].d > s.d) ++failures;
          std::lock_guard<std::mutex> l(mu);
          if (!written.count(s.id)) ++failures;
        }
        if (t == 2 && (*r)[0].id != testing::IdOf(599)) ++failures;
        ++searches;
        index->Stats();
      }
    });
  }
  writer.join();
  for (auto& r : readers) r.join();
  IndexTesting::WaitForPrefilter(*index);
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GE(searches.load(), 30);
  EXPECT_EQ(index->Stats().count, 600u + 10 * 30 - 10);
}

INSTANTIATE_TEST_SUITE_P(Backends, IndexBackendTest,
                         ::testing::Values(BackendKind::kLocal,
                                           BackendKind::kExhaustive),
                         KindName);

// The cost docs/scaling.md puts on a remote engine: its L1 has no weights, so
// new normalisers re-scale every stored vector, and only a change does.
TEST(ExhaustiveBackend, NormaliserGrowthRescalesEveryStoredVector) {
  auto engine = std::make_shared<ExhaustiveEngine>();
  auto index = *Index::CreateWithBackend(
      std::make_unique<ExhaustiveBackend>(engine), TestOptions());
  DescriptorGenerator gen(65, 3, 0.02f);
  ASSERT_TRUE(index->Upsert(gen.Records(0, 400)).ok());
  const uint64_t rescales = engine->rescales();
  const uint64_t vectors = engine->rescaled_vectors();
  // Inside the set's spread: the maxima do not move, nothing is re-scaled.
  DescriptorRecord inside = gen.Record(400);
  inside.descriptor = index->Get(testing::IdOf(7))->descriptor;
  ASSERT_TRUE(index->Upsert({inside}).ok());
  EXPECT_EQ(engine->rescales(), rescales);
  EXPECT_EQ(engine->rescaled_vectors(), vectors);
  // A far item raises both maxima: all 401 stored vectors are re-scaled.
  DescriptorRecord far = gen.Record(401);
  for (float& v : far.descriptor.g) v += 10;
  for (float& v : far.descriptor.l) v += 1;
  const Normalisers old_m = index->Stats().normalisers;
  ASSERT_TRUE(index->Upsert({far}).ok());
  EXPECT_GT(index->Stats().normalisers.m_g, old_m.m_g);
  EXPECT_EQ(engine->rescales(), rescales + 1);
  EXPECT_EQ(engine->rescaled_vectors(), vectors + 401);
  // After the rescale, proposals are still exact in the new space.
  auto top = index->SearchById(testing::IdOf(9), {.k = 10});
  ASSERT_TRUE(top.ok());
  ExpectSameRanking(
      *top, *index->SearchById(testing::IdOf(9), {.k = 10, .exact = true}));
}

}  // namespace
}  // namespace radish::index
