// Searches in parallel with each other and with inserts, deletes and
// background pre-filter rebuilds. Run it under ThreadSanitizer too
// (-DRADISH_SANITIZE=thread): it must report nothing.
#include <atomic>
#include <mutex>
#include <set>
#include <thread>

#include "gtest/gtest.h"
#include "index/index.h"
#include "index/index_testing.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::DescriptorGenerator;

TEST(IndexConcurrency, SearchesStayConsistentDuringWrites) {
  IndexOptions o;
  o.backend.prefilter = "flann-kdtree:trees=2,checks=64";
  o.backend.prefilter_min_items = 300;
  o.backend.rebuild_min_pending = 200;
  o.normaliser.exact_limit = 200;
  auto index = *Index::Create(NewMemoryStore(), o);
  DescriptorGenerator gen(41, 8);
  ASSERT_TRUE(index->Upsert(gen.Records(0, 400)).ok());

  // Ids ever inserted; results may only name these.
  std::mutex mu;  // std, not absl: Debian's absl is not TSan-instrumented
  std::set<std::string> inserted;
  for (size_t i = 0; i < 400; ++i) inserted.insert(testing::IdOf(i));
  std::atomic<bool> done{false};
  std::atomic<int> searches{0}, failures{0};

  std::thread writer([&] {
    DescriptorGenerator wgen(42, 8);
    for (int b = 0; b < 30; ++b) {
      auto batch = wgen.Records(1000 + b * 40, 40);
      {
        std::lock_guard<std::mutex> l(mu);
        for (const auto& r : batch) inserted.insert(r.id);
      }
      if (!index->Upsert(batch).ok()) ++failures;
      if (b % 5 == 4 && !index->Delete({testing::IdOf(1000 + b * 40)}).ok()) {
        ++failures;
      }
    }
    done = true;
  });
  std::vector<std::thread> readers;
  for (int t = 0; t < 4; ++t) {
    readers.emplace_back([&, t] {
      DescriptorGenerator qgen(50 + t, 8);
      while (!done || searches < 40) {
        SearchOptions so;
        so.k = 15;
        so.exact = (t == 3);
        so.component = t == 2 ? Component::kLocal : Component::kHybrid;
        auto r = t == 1 ? index->SearchById(testing::IdOf(10), so)
                        : index->Search(qgen.Next(), so);
        if (!r.ok() || r->size() != 15u) {
          ++failures;
          continue;
        }
        std::set<std::string> seen;
        for (size_t i = 0; i < r->size(); ++i) {
          const SearchResult& s = (*r)[i];
          if (!seen.insert(s.id).second) ++failures;  // no duplicates
          if (i > 0 && ((*r)[i - 1].d > s.d ||
                        ((*r)[i - 1].d == s.d && (*r)[i - 1].id > s.id))) {
            ++failures;  // sorted by (d, id)
          }
        }
        {
          std::lock_guard<std::mutex> l(mu);
          for (const auto& s : *r) {
            if (!inserted.count(s.id)) ++failures;
          }
        }
        if (t == 1 && (*r)[0].id != testing::IdOf(10)) ++failures;
        ++searches;
        index->Stats();
      }
    });
  }
  writer.join();
  for (auto& r : readers) r.join();
  IndexTesting::WaitForPrefilter(*index);
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GE(searches.load(), 40);
  const IndexStats s = index->Stats();
  EXPECT_EQ(s.count, 400u + 30 * 40 - 6);
  EXPECT_GE(s.backend.prefilter_builds, 1u);
}

}  // namespace
}  // namespace radish::index
