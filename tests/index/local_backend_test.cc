// LocalBackend's weighted proposals (vector_backend.h ProposeWeighted):
// weights follow the pre-filter's points to the rows they are now, and
// weights made for an earlier build are not applied to a later one.
#include "index/backend/local_backend.h"

#include <algorithm>
#include <memory>
#include <set>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::DescriptorGenerator;

class LocalBackendWeightsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    LocalBackendOptions o;
    o.background_rebuild = false;
    o.prefilter_min_items = 500;
    o.rebuild_min_pending = 100;
    auto b = LocalBackend::Create(NewMemoryStore(), o, nullptr);
    ASSERT_TRUE(b.ok()) << b.status();
    backend_ = *std::move(b);
    WriteBatch batch;
    batch.puts = gen_.Records(0, 1000);
    ASSERT_TRUE(backend_->Write(std::move(batch), kScale).ok());
  }
  // Writes puts of ids first..first+n-1 and deletes of `deletes`.
  void Write(size_t first, size_t n, std::vector<std::string> deletes) {
    WriteBatch batch;
    batch.puts = gen_.Records(first, n);
    batch.deletes = std::move(deletes);
    ASSERT_TRUE(backend_->Write(std::move(batch), kScale).ok());
  }

  static constexpr Normalisers kScale{0.5, 0.1};
  DescriptorGenerator gen_{17, 8};
  std::unique_ptr<LocalBackend> backend_;
};

TEST_F(LocalBackendWeightsTest, WeightsFollowPointsToTheirRows) {
  Write(1000, 0, {testing::IdOf(3), testing::IdOf(500)});
  ASSERT_TRUE(backend_
                  ->Read([&](const BackendView& view) {
                    EXPECT_EQ(view.source_build(), 1u);
                    // Each live row weighs its own number; the deleted
                    // items' points weigh -1.
                    const ProposalWeights w = view.MakeProposalWeights(
                        [](size_t row) { return static_cast<float>(row); }, -1);
                    EXPECT_EQ(w.source_build, 1u);
                    EXPECT_EQ(w.by_point.size(), 1000u);
                    std::multiset<float> seen(w.by_point.begin(),
                                              w.by_point.end());
                    EXPECT_EQ(seen.count(-1.0f), 2u);
                    for (size_t r = 0; r < view.rows().size(); ++r) {
                      EXPECT_EQ(seen.count(static_cast<float>(r)), 1u) << r;
                    }
                    return absl::OkStatus();
                  })
                  .ok());
}

TEST_F(LocalBackendWeightsTest, WeightsOfAnEarlierBuildAreNotApplied) {
  ProposalWeights old;
  std::vector<float> query;
  ASSERT_TRUE(backend_
                  ->Read([&](const BackendView& view) {
                    // Weights that would reorder every proposal.
                    old = view.MakeProposalWeights(
                        [](size_t row) { return 1.0f + row % 7; }, 1);
                    std::vector<float> scratch(testing::kG + testing::kL);
                    const float* r = view.rows().row(10, scratch.data());
                    query.assign(r, r + scratch.size());
                    return absl::OkStatus();
                  })
                  .ok());
  Write(1000, 200, {});  // past rebuild_min_pending: a second build
  ASSERT_TRUE(backend_
                  ->Read([&](const BackendView& view) {
                    EXPECT_EQ(view.source_build(), 2u);
                    auto plain = view.Propose(query.data(), 30, 0);
                    auto weighted =
                        view.ProposeWeighted(query.data(), 30, 0, old, 10);
                    EXPECT_TRUE(plain.ok() && weighted.ok());
                    EXPECT_EQ((*weighted)->weighted, **plain);
                    EXPECT_EQ((*weighted)->plain, **plain);
                    // Weights for this build do reorder them.
                    const ProposalWeights now = view.MakeProposalWeights(
                        [](size_t row) { return 1.0f + row % 7; }, 1);
                    auto reweighted =
                        view.ProposeWeighted(query.data(), 30, 0, now, 10);
                    EXPECT_TRUE(reweighted.ok());
                    EXPECT_NE((*reweighted)->weighted, **plain);
                    // The same search's plain nearest are the plain ones.
                    auto plain10 = view.Propose(query.data(), 10, 0);
                    EXPECT_EQ((*reweighted)->plain, **plain10);
                    return absl::OkStatus();
                  })
                  .ok());
}

}  // namespace
}  // namespace radish::index
