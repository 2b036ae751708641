// RowSet's prefetch walk: every row visited once, in order, each fetched
// `ahead` rows before its visit; ConcatRowSet sends the hint to the part
// that holds the row.
#include "index/distance/row_set.h"

#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace radish::index {
namespace {

// Records every Prefetch and visit, in the order they happen.
class RecordingRowSet final : public RowSet {
 public:
  explicit RecordingRowSet(size_t n, std::vector<std::string>* log)
      : n_(n), log_(log) {}
  size_t size() const override { return n_; }
  const float* row(size_t /*i*/, float* scratch) const override {
    return scratch;
  }
  absl::string_view id(size_t /*i*/) const override { return "x"; }
  void Prefetch(size_t i) const override {
    log_->push_back(absl::StrCat("fetch ", i));
  }

 private:
  size_t n_;
  std::vector<std::string>* log_;
};

TEST(VisitPrefetched, FetchesEachRowAheadOfItsVisit) {
  std::vector<std::string> log;
  const RecordingRowSet rows(100, &log);
  const std::vector<size_t> order = {42, 7, 99, 3, 58};
  VisitPrefetched(rows, order, 2,
                  [&](size_t r) { log.push_back(absl::StrCat("visit ", r)); });
  const std::vector<std::string> want = {
      "fetch 42", "fetch 7",  "fetch 99", "visit 42", "fetch 3",
      "visit 7",  "fetch 58", "visit 99", "visit 3",  "visit 58"};
  EXPECT_EQ(log, want);
}

TEST(VisitPrefetched, AheadBeyondTheOrderOrZeroStillVisitsEveryRow) {
  for (size_t ahead : {size_t{0}, size_t{1}, size_t{10}}) {
    std::vector<std::string> log;
    const RecordingRowSet rows(10, &log);
    const std::vector<size_t> order = {4, 1, 8};
    std::vector<size_t> visited;
    VisitPrefetched(rows, order, ahead,
                    [&](size_t r) { visited.push_back(r); });
    EXPECT_EQ(visited, order) << "ahead " << ahead;
    size_t fetches = 0;
    for (const std::string& entry : log) fetches += entry.starts_with("fetch");
    EXPECT_EQ(fetches, ahead == 0 ? 0u : order.size()) << "ahead " << ahead;
  }
  std::vector<std::string> log;
  const RecordingRowSet rows(1, &log);
  size_t visits = 0;
  VisitPrefetched(rows, {}, 4, [&](size_t) { ++visits; });
  EXPECT_EQ(visits, 0u);
  EXPECT_TRUE(log.empty());
}

TEST(ConcatRowSet, PrefetchGoesToThePartHoldingTheRow) {
  std::vector<std::string> a_log, b_log;
  const RecordingRowSet a(3, &a_log), b(5, &b_log);
  const ConcatRowSet both(a, b);
  both.Prefetch(2);
  both.Prefetch(3);
  both.Prefetch(7);
  EXPECT_EQ(a_log, std::vector<std::string>{"fetch 2"});
  EXPECT_EQ(b_log, (std::vector<std::string>{"fetch 0", "fetch 4"}));
}

TEST(DenseRowSet, PrefetchLeavesEveryRowAsItWas) {
  DenseRowSet rows(5);
  for (int i = 0; i < 4; ++i) {
    const std::vector<float> row(5, float(i) + 0.25f);
    rows.Add(absl::StrCat("id", i), row.data());
  }
  for (size_t i = 0; i < rows.size(); ++i) rows.Prefetch(i);
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t d = 0; d < 5; ++d) EXPECT_EQ(rows.row(i)[d], float(i) + 0.25f);
  }
}

}  // namespace
}  // namespace radish::index
