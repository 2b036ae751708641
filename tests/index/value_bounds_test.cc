// IndexOptions::value_bounds: a record or query outside its identity's value
// range is InvalidArgument naming the value, changes nothing (count,
// normalisers, stored items), and the index keeps serving; identities
// without bounds, and bounds of the wrong length, accept any finite value.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using ::testing::HasSubstr;
using testing::kG;
using testing::kL;

IndexOptions Bounded(size_t length = kG + kL) {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.value_bounds = [length](const DescriptorIdentity& id)
      -> std::optional<ValueBounds> {
    if (id.params != testing::kParams) return std::nullopt;
    ValueBounds b;
    b.upper.assign(length, 1.0f);  // the generator's values are below 1
    return b;
  };
  return o;
}

std::unique_ptr<Index> Filled(const IndexOptions& o, size_t n) {
  auto index = Index::Create(NewMemoryStore(), o);
  EXPECT_TRUE(index.ok()) << index.status();
  testing::DescriptorGenerator gen(1);
  EXPECT_TRUE((*index)->Upsert(gen.Records(0, n)).ok());
  return *std::move(index);
}

TEST(ValueBoundsTest, OutOfRangeRecordsAreRefusedAndChangeNothing) {
  auto index = Filled(Bounded(), 50);
  const IndexStats before = index->Stats();
  testing::DescriptorGenerator gen(2);
  struct Case {
    bool global;
    size_t at;
    float value;
    const char* says;
  };
  for (const Case& c : std::vector<Case>{{true, 3, 3e38f, "G[3] is 3e+38"},
                                         {true, 0, -1e-3f, "G[0] is -0.001"},
                                         {false, 467, 1.5f, "L[467] is 1.5"}}) {
    std::vector<DescriptorRecord> batch = gen.Records(100, 3);
    (c.global ? batch[1].descriptor.g : batch[1].descriptor.l)[c.at] = c.value;
    const absl::Status s = index->Upsert(batch);
    ASSERT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
    EXPECT_THAT(s.message(), HasSubstr(c.says));
    EXPECT_THAT(s.message(), HasSubstr(absl::StrCat("item '", batch[1].id)));
    EXPECT_THAT(s.message(), HasSubstr("outside [0, 1]"));
    // The whole batch is refused.
    EXPECT_EQ(index->Get(batch[0].id).status().code(),
              absl::StatusCode::kNotFound);
  }
  const IndexStats after = index->Stats();
  EXPECT_EQ(after.count, before.count);
  EXPECT_EQ(after.normalisers.m_g, before.normalisers.m_g);
  EXPECT_EQ(after.normalisers.m_l, before.normalisers.m_l);
  SearchOptions o;
  auto served = index->Search(gen.Next(), o);
  ASSERT_TRUE(served.ok()) << served.status();
  EXPECT_EQ(served->size(), 10u);
  // The ends of the range are in it (-0 compares equal to 0).
  std::vector<DescriptorRecord> edge = gen.Records(200, 1);
  edge[0].descriptor.g[0] = -0.0f;
  edge[0].descriptor.l[0] = 1.0f;
  EXPECT_TRUE(index->Upsert(edge).ok());
}

TEST(ValueBoundsTest, OutOfRangeQueriesAreRefused) {
  auto index = Filled(Bounded(), 30);
  testing::DescriptorGenerator gen(3);
  Descriptor q = gen.Next();
  q.l[10] = 7;
  SearchOptions o;
  auto one = index->Search(q, o);
  ASSERT_EQ(one.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(one.status().message(), HasSubstr("the query: L[10] is 7"));
  auto poses = index->Search(std::vector<Descriptor>{gen.Next(), q}, o);
  ASSERT_EQ(poses.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(poses.status().message(), HasSubstr("query pose 1: L[10] is 7"));
  EXPECT_TRUE(index->Search(gen.Next(), o).ok());
}

TEST(ValueBoundsTest, UnboundedIdentitiesAndUnusableBoundsAcceptFiniteValues) {
  testing::DescriptorGenerator gen(4);
  for (IndexOptions o : {IndexOptions{}, Bounded(/*length=*/5)}) {
    o.backend.background_rebuild = false;
    auto index = Index::Create(NewMemoryStore(), o);
    ASSERT_TRUE(index.ok());
    std::vector<DescriptorRecord> batch = gen.Records(0, 2);
    batch[0].descriptor.g[0] = 3e38f;
    batch[1].descriptor.l[0] = -2;
    EXPECT_TRUE((*index)->Upsert(batch).ok());
    // Finite is still required.
    batch[0].descriptor.g[0] = INFINITY;
    EXPECT_EQ((*index)->Upsert(batch).code(),
              absl::StatusCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace radish::index
