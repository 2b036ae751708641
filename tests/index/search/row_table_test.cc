// RowTable's frozen views: shared without copying, never changed by later
// writes (copy-on-write), and the table itself stays correct.
#include "index/search/row_table.h"

#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace radish::index {
namespace {

constexpr size_t kDim = 3;

std::vector<float> RowFor(size_t i) {
  return {float(i), float(i) + 0.5f, float(i) * 2};
}

RowTable Filled(size_t n) {
  RowTable t(kDim);
  for (size_t i = 0; i < n; ++i) {
    t.Append(absl::StrCat("id", i), i, RowFor(i).data());
  }
  return t;
}

void ExpectRow(const float* row, size_t i) {
  const std::vector<float> want = RowFor(i);
  for (size_t d = 0; d < kDim; ++d) EXPECT_EQ(row[d], want[d]) << "row " << i;
}

TEST(RowTable, FreezeSharesRowsWithoutCopying) {
  RowTable t = Filled(RowTable::kChunkRows + 10);
  RowTable::Frozen f = t.Freeze();
  ASSERT_EQ(f.n, t.size());
  for (size_t i = 0; i < f.n; ++i) EXPECT_EQ(f.row(i), t.row(i));
  EXPECT_EQ(t.copied_chunks(), 0u);
}

TEST(RowTable, WritesAfterFreezeLeaveTheFrozenViewUnchanged) {
  const size_t n = 2 * RowTable::kChunkRows + 5;
  RowTable t = Filled(n);
  RowTable::Frozen f = t.Freeze();
  // Swap-removes move rows into holes inside frozen chunks; removing the
  // tail pops a chunk; appends then refill rows the view still holds.
  ASSERT_TRUE(t.Remove("id3"));
  ASSERT_TRUE(t.Remove(absl::StrCat("id", RowTable::kChunkRows + 1)));
  for (size_t i = n - 1; i >= 2 * RowTable::kChunkRows - 20; --i) {
    if (i == 3 || i == RowTable::kChunkRows + 1) continue;
    ASSERT_TRUE(t.Remove(absl::StrCat("id", i))) << i;
  }
  for (size_t i = 0; i < 30; ++i) {
    const std::vector<float> row = RowFor(100000 + i);
    t.Append(absl::StrCat("new", i), 100000 + i, row.data());
  }
  for (size_t i = 0; i < f.n; ++i) ExpectRow(f.row(i), i);
  EXPECT_GT(t.copied_chunks(), 0u);
  // The table itself holds what it should.
  for (size_t r = 0; r < t.size(); ++r) {
    const uint64_t doc = t.doc(r);
    ExpectRow(t.row(r), doc);
    EXPECT_EQ(t.FindDoc(doc), r);
  }
}

TEST(RowTable, WritesWithoutAFrozenViewCopyNothing) {
  RowTable t = Filled(RowTable::kChunkRows + 10);
  { RowTable::Frozen f = t.Freeze(); }  // released at once
  ASSERT_TRUE(t.Remove("id0"));
  t.Append("again", 5000, RowFor(5000).data());
  EXPECT_EQ(t.copied_chunks(), 0u);
}

// Keys travel with their rows: appended, moved into holes by removals,
// frozen and copied on write exactly as the rows.
TEST(RowTable, KeysFollowTheirRows) {
  auto key_for = [](size_t i) {
    return std::vector<float>{-float(i), 7.0f, float(i) * 3, 1.0f};
  };
  const size_t n = RowTable::kChunkRows + 40;
  RowTable t(kDim, 4);
  ASSERT_EQ(t.key_dim(), 4u);
  for (size_t i = 0; i < n; ++i) {
    t.Append(absl::StrCat("id", i), i, RowFor(i).data(), key_for(i).data());
  }
  RowTable::Frozen keys = t.FreezeKeys();
  ASSERT_EQ(keys.n, n);
  EXPECT_EQ(keys.dim, 4u);
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(keys.row(i), t.key(i));
  ASSERT_TRUE(t.Remove("id5"));  // the last row moves into row 5
  ASSERT_TRUE(t.Remove(absl::StrCat("id", n - 2)));
  for (size_t r = 0; r < t.size(); ++r) {
    const size_t i = t.doc(r);
    ExpectRow(t.row(r), i);
    EXPECT_EQ(std::vector<float>(t.key(r), t.key(r) + 4), key_for(i)) << r;
  }
  // The frozen keys did not change.
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(std::vector<float>(keys.row(i), keys.row(i) + 4), key_for(i));
  }
  EXPECT_GT(t.copied_chunks(), 0u);
  EXPECT_GT(t.memory_bytes(), Filled(n).memory_bytes());
}

}  // namespace
}  // namespace radish::index
