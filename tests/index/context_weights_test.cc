// ContextWeights (index/context_weights.h): the weights contextual ranking
// proposes with, over a stand-in view that counts how often they are made.
#include "index/context_weights.h"

#include <atomic>
#include <cmath>
#include <functional>
#include <future>
#include <optional>
#include <string>
#include <thread>

#include "gtest/gtest.h"
#include "index/search/row_table.h"

namespace radish::index {
namespace {

// Rows a, b, c, d and a source of build `build` over them and one item
// deleted since (its point weighs `absent`).
class FakeView final : public BackendView {
 public:
  explicit FakeView(uint64_t build) : build_(build), rows_(1) {
    const float v = 0;
    for (const char* id : {"a", "b", "c", "d"}) rows_.Append(id, next_++, &v);
  }
  const std::optional<DescriptorIdentity>& identity() const override {
    return identity_;
  }
  const RowSet& rows() const override { return rows_; }
  std::optional<size_t> FindId(absl::string_view id) const override {
    return rows_.FindId(id);
  }
  Normalisers normalisers() const override { return {}; }
  absl::StatusOr<std::optional<std::vector<size_t>>> Propose(
      const float*, size_t, int) const override {
    return std::nullopt;
  }
  uint64_t source_build() const override { return build_; }
  ProposalWeights MakeProposalWeights(absl::FunctionRef<float(size_t)> weight,
                                      float absent) const override {
    ++made;
    if (while_making) while_making();
    ProposalWeights w{build_, {}};
    for (size_t r = 0; r < rows_.size(); ++r) w.by_point.push_back(weight(r));
    w.by_point.push_back(absent);
    return w;
  }

  mutable std::atomic<int> made{0};
  std::function<void()> while_making;

 private:
  uint64_t build_;
  RowTable rows_;
  uint64_t next_ = 1;
  std::optional<DescriptorIdentity> identity_;
};

// Radii for a, b and c (d has none yet: written since), as a whole
// computation numbered `serial` made them.
ContextTable Radii(uint64_t serial) {
  ContextTable t;
  t.serial = serial;
  t.by_id["a"].radius = 4;
  t.by_id["b"].radius = 0.25;
  t.by_id["c"].radius = 1;
  return t;
}

TEST(ContextWeights, ItemsWeighOneOverTheRootOfTheirRadius) {
  ContextWeights weights;
  FakeView view(1);
  const auto w = weights.For(view, Radii(1));
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->source_build, 1u);
  ASSERT_EQ(w->by_point.size(), 5u);
  EXPECT_FLOAT_EQ(w->by_point[0], 0.5f);  // a: 1 / sqrt(4)
  EXPECT_FLOAT_EQ(w->by_point[1], 2.0f);  // b: 1 / sqrt(0.25)
  EXPECT_FLOAT_EQ(w->by_point[2], 1.0f);  // c
  // d has no radius and the deleted item's point none: both weigh as the
  // median radius (1) does.
  EXPECT_FLOAT_EQ(w->by_point[3], 1.0f);
  EXPECT_FLOAT_EQ(w->by_point[4], 1.0f);
}

TEST(ContextWeights, AZeroRadiusWeighsAsTheSmallestOne) {
  ContextWeights weights;
  FakeView view(1);
  ContextTable radii = Radii(1);
  radii.by_id["a"].radius = 0;  // identical copies
  const auto w = weights.For(view, radii);
  ASSERT_NE(w, nullptr);
  EXPECT_TRUE(std::isfinite(w->by_point[0]));
  EXPECT_FLOAT_EQ(w->by_point[0],
                  static_cast<float>(1 / std::sqrt(kMinContextRadius)));
}

TEST(ContextWeights, NoneWithoutASourceOrRadii) {
  ContextWeights weights;
  FakeView no_source(0);
  EXPECT_EQ(weights.For(no_source, Radii(1)), nullptr);
  FakeView view(1);
  EXPECT_EQ(weights.For(view, ContextTable{}), nullptr);  // no radii yet
  EXPECT_EQ(weights.For(view, Radii(0)), nullptr);        // never published
  EXPECT_EQ(no_source.made + view.made, 0);
}

// Made once per source build and whole computation of the radii, and shared.
TEST(ContextWeights, MadeAgainOnlyForANewBuildOrNewRadii) {
  ContextWeights weights;
  FakeView view(1);
  ContextTable radii = Radii(1);
  const auto first = weights.For(view, radii);
  EXPECT_EQ(weights.For(view, radii), first);
  // Single writes change radii in place and keep the serial: still shared.
  radii.by_id["a"].radius = 9;
  EXPECT_EQ(weights.For(view, radii), first);
  EXPECT_EQ(view.made, 1);
  // A new whole computation.
  const auto second = weights.For(view, Radii(2));
  EXPECT_NE(second, first);
  EXPECT_EQ(view.made, 2);
  // A new build of the source.
  FakeView rebuilt(2);
  const auto third = weights.For(rebuilt, Radii(2));
  EXPECT_EQ(third->source_build, 2u);
  EXPECT_EQ(rebuilt.made, 1);
  // The weights handed out earlier stay valid.
  EXPECT_EQ(first->source_build, 1u);
  EXPECT_FLOAT_EQ(first->by_point[0], 0.5f);
}

// While one search makes the weights, others propose plainly (null) rather
// than wait; once made, every search shares them.
TEST(ContextWeights, SearchesDoNotWaitWhileTheyAreMade) {
  ContextWeights weights;
  FakeView view(1);
  std::promise<void> entered, release;
  std::shared_future<void> released = release.get_future().share();
  view.while_making = [&] {
    entered.set_value();
    released.wait();
  };
  const ContextTable radii = Radii(1);
  std::shared_ptr<const ProposalWeights> first;
  std::thread maker([&] { first = weights.For(view, radii); });
  entered.get_future().wait();
  EXPECT_EQ(weights.For(view, radii), nullptr);
  release.set_value();
  maker.join();
  ASSERT_NE(first, nullptr);
  view.while_making = nullptr;
  EXPECT_EQ(weights.For(view, radii), first);
  EXPECT_EQ(view.made, 1);
}

}  // namespace
}  // namespace radish::index
