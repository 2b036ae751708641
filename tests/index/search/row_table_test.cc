// RowTable's frozen views: shared without copying, never changed by later
// writes (copy-on-write), and the table itself stays correct; a keyed
// table's rows rebuilt from keys and ranks.
#include "index/search/row_table.h"

#include <cstring>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/search/orbit_ranks.h"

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
  float scratch[kDim];
  for (size_t i = 0; i < f.n; ++i) EXPECT_EQ(f.row(i), t.row(i, scratch));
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
    float scratch[kDim];
    ExpectRow(t.row(r, scratch), doc);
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

// A keyed table's group: G = 3 values cycled, L = 1 value no pose moves
// and 2 swapped.
std::shared_ptr<const PoseGroup> KeyedGroup() {
  return *PoseGroup::Create(
      {{0, 1, 2, 3, 4, 5}, {1, 2, 0, 3, 5, 4}, {2, 0, 1, 3, 4, 5}}, 3, 3);
}

// Row i of a keyed table, with ties within the orbits.
std::vector<float> KeyedRowFor(size_t i) {
  const float a = float(i % 7), b = float(i % 3);
  return {a, b, -a, 0.5f, b, float(i)};
}

void ExpectKeyedRow(const RowTable& t, size_t r, size_t i) {
  std::vector<float> scratch(6);
  const float* row = t.row(r, scratch.data());
  const std::vector<float> want = KeyedRowFor(i);
  EXPECT_EQ(std::memcmp(row, want.data(), 6 * sizeof(float)), 0) << r;
  std::vector<float> key(6);
  KeyedGroup()->Key(want.data(), key.data());
  EXPECT_EQ(std::vector<float>(t.key(r), t.key(r) + 6), key) << r;
}

// A keyed table keeps keys and ranks, not rows: rows come back exactly,
// and keys and ranks are appended, moved into holes by removals, frozen and
// copied on write as rows are.
TEST(RowTable, KeyedRowsComeBackWithTheirKeys) {
  const std::shared_ptr<const PoseGroup> group = KeyedGroup();
  const size_t n = RowTable::kChunkRows + 40;
  RowTable t(6, group), plain(6);
  ASSERT_TRUE(t.keyed());
  ASSERT_FALSE(plain.keyed());
  std::vector<float> key(6);
  std::vector<uint8_t> ranks(group->moving_count());
  for (size_t i = 0; i < n; ++i) {
    const std::string id = absl::StrCat("id", i);
    const std::vector<float> row = KeyedRowFor(i);
    if (i % 2 == 0) {
      t.Append(id, i, row.data());
    } else {  // what a writer encodes before taking the lock
      EncodeRow(*group, row.data(), key.data(), ranks.data());
      t.AppendEncoded(id, i, key.data(), ranks.data());
    }
    plain.Append(id, i, row.data());
  }
  RowTable::Frozen keys = t.Freeze();
  ASSERT_EQ(keys.n, n);
  EXPECT_EQ(keys.dim, 6u);
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(keys.row(i), t.key(i));
  for (size_t r = 0; r < n; ++r) ExpectKeyedRow(t, r, r);
  for (const std::string& id :
       std::vector<std::string>{"id5", absl::StrCat("id", n - 2)}) {
    ASSERT_TRUE(t.Remove(id));  // the last row moves into the hole
    ASSERT_TRUE(plain.Remove(id));
  }
  for (size_t r = 0; r < t.size(); ++r) ExpectKeyedRow(t, r, t.doc(r));
  // The frozen keys did not change.
  for (size_t i = 0; i < n; ++i) {
    const std::vector<float> row = KeyedRowFor(i);
    KeyedGroup()->Key(row.data(), key.data());
    EXPECT_EQ(std::vector<float>(keys.row(i), keys.row(i) + 6), key);
  }
  EXPECT_GT(t.copied_chunks(), 0u);
  // Four bytes a value and one a moving value, against four a value.
  const size_t chunks =
      (t.size() + RowTable::kChunkRows - 1) / RowTable::kChunkRows;
  EXPECT_EQ(t.memory_bytes(), plain.memory_bytes() + chunks *
                                                         RowTable::kChunkRows *
                                                         group->moving_count());
}

TEST(RowTable, PrefetchLeavesEveryRowAsItWas) {
  const size_t n = RowTable::kChunkRows + 3;  // the last row ends a chunk's use
  RowTable keyed(6, KeyedGroup());
  RowTable plain = Filled(n);
  for (size_t i = 0; i < n; ++i) {
    keyed.Append(absl::StrCat("id", i), i, KeyedRowFor(i).data());
  }
  for (size_t r = 0; r < n; ++r) {
    keyed.Prefetch(r);
    plain.Prefetch(r);
  }
  float scratch[kDim];
  for (size_t r = 0; r < n; ++r) {
    ExpectKeyedRow(keyed, r, r);
    ExpectRow(plain.row(r, scratch), r);
  }
}

}  // namespace
}  // namespace radish::index
