// Recall of the FLANN pre-filter + exact re-ranking against the exact scan,
// on clustered random descriptors. The floors are measured values with a
// margin (measured on this generator, seed 31: kd-tree 0.960, k-means
// 1.000); the figures are printed and recorded as test properties.
#include <set>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::DescriptorGenerator;

double RecallAt10(const Index& index, DescriptorGenerator& queries,
                  const SearchOptions& approx, int n_queries) {
  SearchOptions exact = approx;
  exact.exact = true;
  double hits = 0;
  for (int i = 0; i < n_queries; ++i) {
    const Descriptor q = queries.Next();
    auto want = index.Search(q, exact);
    auto got = index.Search(q, approx);
    EXPECT_TRUE(want.ok() && got.ok());
    std::set<std::string> ids;
    for (const auto& r : *want) ids.insert(r.id);
    for (const auto& r : *got) hits += ids.count(r.id);
  }
  return hits / (10.0 * n_queries);
}

struct Case {
  const char* prefilter;
  int candidate_factor;
  double floor;
};

TEST(PrefilterRecall, MeetsMeasuredFloorsOnClusteredData) {
  // 20,000 descriptors around 200 centres; queries from the same
  // distribution, not stored.
  for (const Case& c :
       {Case{"flann-kdtree:trees=4,checks=128", 8, 0.93},
        Case{"flann-kmeans:branching=32,iterations=5,checks=128", 8, 0.97}}) {
    IndexOptions o;
    o.backend.prefilter = c.prefilter;
    o.backend.background_rebuild = false;
    auto index = *Index::Create(NewMemoryStore(), o);
    DescriptorGenerator gen(31, 200, 0.1f);
    for (int b = 0; b < 10; ++b) {
      ASSERT_TRUE(index->Upsert(gen.Records(b * 2000, 2000)).ok());
    }
    ASSERT_GT(index->Stats().backend.prefilter_items, 0u);
    DescriptorGenerator queries(31, 200, 0.1f);  // same centres
    queries.Records(0, 20000);                   // skip the stored ones
    SearchOptions so;
    so.k = 10;
    so.candidate_factor = c.candidate_factor;
    const double recall = RecallAt10(*index, queries, so, 200);
    RecordProperty(absl::StrFormat("recall_at_10 %s", c.prefilter),
                   absl::StrFormat("%.4f", recall));
    std::printf("recall@10 %s cf=%d: %.4f\n", c.prefilter, c.candidate_factor,
                recall);
    EXPECT_GE(recall, c.floor) << c.prefilter;
  }
}

}  // namespace
}  // namespace radish::index
