// Bulk loads (index/bulk_load.h): the same index as upserting the records
// and recomputing the normalisers, one pre-filter build, searches and writes
// refused meanwhile, errors per record, the profile enforced, and an
// interrupted load (an injected write failure, then a power cut) finished
// on the next open.
#include "index/bulk_load.h"

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "index/error_reason.h"
#include "index/index.h"
#include "index/storage/mem_file_env.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::DescriptorGenerator;

IndexOptions TestOptions() {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.backend.prefilter_min_items = 200;
  o.normaliser.exact_limit = 150;  // the loads below go approximate
  return o;
}

std::unique_ptr<Index> MemoryIndex(const IndexOptions& o = TestOptions()) {
  absl::StatusOr<std::unique_ptr<Index>> index =
      Index::Create(NewMemoryStore(), o);
  EXPECT_TRUE(index.ok()) << index.status();
  return *std::move(index);
}

std::unique_ptr<BulkLoad> Start(Index& index, bool upsert = false) {
  absl::StatusOr<std::unique_ptr<BulkLoad>> load =
      index.StartBulkLoad(BulkLoadOptions{.upsert = upsert});
  EXPECT_TRUE(load.ok()) << load.status();
  return *std::move(load);
}

// Loads `records` in batches of `per_batch`; every record must be stored.
void LoadAll(BulkLoad& load, const std::vector<DescriptorRecord>& records,
             size_t per_batch) {
  for (size_t i = 0; i < records.size(); i += per_batch) {
    std::vector<DescriptorRecord> batch(
        records.begin() + i,
        records.begin() + std::min(records.size(), i + per_batch));
    absl::StatusOr<std::vector<RefusedRecord>> refused =
        load.Add(std::move(batch));
    ASSERT_TRUE(refused.ok()) << refused.status();
    EXPECT_TRUE(refused->empty()) << refused->front().status;
  }
}

std::vector<std::string> Ids(const std::vector<SearchResult>& results) {
  std::vector<std::string> ids;
  for (const SearchResult& r : results) ids.push_back(r.id);
  return ids;
}

TEST(BulkLoad, GivesTheIndexThatUpsertingAndRecomputingGives) {
  DescriptorGenerator gen(7, 8);
  const std::vector<DescriptorRecord> records = gen.Records(0, 600);
  std::unique_ptr<Index> upserted = MemoryIndex();
  for (size_t i = 0; i < records.size(); i += 100) {
    ASSERT_TRUE(upserted
                    ->Upsert(std::vector<DescriptorRecord>(
                        records.begin() + i, records.begin() + i + 100))
                    .ok());
  }
  ASSERT_TRUE(upserted->RecomputeNormalisers().ok());

  std::unique_ptr<Index> loaded = MemoryIndex();
  std::unique_ptr<BulkLoad> load = Start(*loaded);
  LoadAll(*load, records, 250);
  EXPECT_EQ(load->stored(), 600u);
  // Nothing is built while the load runs.
  EXPECT_EQ(loaded->Stats().backend.prefilter_builds, 0u);
  EXPECT_TRUE(loaded->Stats().bulk_loading);
  ASSERT_TRUE(load->Commit().ok());

  const IndexStats a = upserted->Stats(), b = loaded->Stats();
  EXPECT_FALSE(b.bulk_loading);
  EXPECT_EQ(b.count, 600u);
  EXPECT_EQ(b.normalisers.m_g, a.normalisers.m_g);
  EXPECT_EQ(b.normalisers.m_l, a.normalisers.m_l);
  EXPECT_TRUE(b.normaliser_approximate);
  EXPECT_FALSE(b.normaliser_stale);
  EXPECT_EQ(b.backend.prefilter_builds, 1u);  // once, at Commit
  EXPECT_EQ(b.backend.prefilter_items, 600u);
  for (int q = 0; q < 5; ++q) {
    const Descriptor query = gen.Next();
    for (bool exact : {true, false}) {
      SearchOptions o;
      o.k = 20;
      o.exact = exact;
      absl::StatusOr<std::vector<SearchResult>> x = upserted->Search(query, o);
      absl::StatusOr<std::vector<SearchResult>> y = loaded->Search(query, o);
      ASSERT_TRUE(x.ok() && y.ok());
      EXPECT_EQ(Ids(*x), Ids(*y));
    }
  }
  // The records came through whole.
  absl::StatusOr<DescriptorRecord> got = loaded->Get(records[123].id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->descriptor.g, records[123].descriptor.g);
  EXPECT_EQ(got->metadata, records[123].metadata);
}

TEST(BulkLoad, SearchesAndOtherWritesWaitForTheCommit) {
  DescriptorGenerator gen(8);
  std::unique_ptr<Index> index = MemoryIndex();
  ASSERT_TRUE(index->Upsert(gen.Records(0, 10)).ok());
  const Normalisers before = index->Stats().normalisers;
  std::unique_ptr<BulkLoad> load = Start(*index);
  LoadAll(*load, gen.Records(10, 50), 50);

  const absl::StatusOr<std::vector<SearchResult>> search =
      index->Search(gen.Next(), SearchOptions{});
  EXPECT_TRUE(absl::IsUnavailable(search.status())) << search.status();
  EXPECT_NE(search.status().message().find("bulk load"), std::string::npos);
  EXPECT_TRUE(absl::IsUnavailable(index->SearchById("m0000001", {}).status()));
  EXPECT_TRUE(absl::IsUnavailable(index->Upsert(gen.Records(100, 1))));
  EXPECT_TRUE(absl::IsUnavailable(index->Delete({"m0000001"})));
  EXPECT_TRUE(absl::IsUnavailable(index->RecomputeNormalisers()));
  EXPECT_TRUE(
      absl::IsUnavailable(index->StartBulkLoad(BulkLoadOptions{}).status()));
  // Reads of records go on, and see what the load stored.
  EXPECT_TRUE(index->Get("m0000042").ok());
  EXPECT_EQ(index->Stats().count, 60u);
  EXPECT_EQ(index->Stats().bulk_loaded, 50u);
  EXPECT_EQ(index->Stats().normalisers.m_g, before.m_g);

  ASSERT_TRUE(load->Commit().ok());
  absl::StatusOr<std::vector<SearchResult>> after =
      index->Search(gen.Next(), SearchOptions{});
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_EQ(after->size(), 10u);
  EXPECT_GE(index->Stats().normalisers.m_g, before.m_g);
  EXPECT_TRUE(index->Upsert(gen.Records(100, 1)).ok());
  EXPECT_TRUE(
      absl::IsFailedPrecondition(load->Add(gen.Records(200, 1)).status()));
}

TEST(BulkLoad, ABadRecordIsRefusedByIdAndTheRestLoad) {
  DescriptorGenerator gen(9);
  std::unique_ptr<Index> index = MemoryIndex();
  ASSERT_TRUE(index->Upsert(gen.Records(0, 5)).ok());
  std::unique_ptr<BulkLoad> load = Start(*index);
  LoadAll(*load, gen.Records(5, 5), 5);

  std::vector<DescriptorRecord> batch = gen.Records(10, 6);
  batch[1].descriptor.g[3] = std::numeric_limits<float>::quiet_NaN();
  batch[2].descriptor.params = "bin=15,grid=3";  // another identity
  batch[3] = gen.Record(2);                      // already stored
  batch[4] = gen.Record(7);                      // loaded already
  batch[5].id = "";                              // no id
  absl::StatusOr<std::vector<RefusedRecord>> refused = load->Add(batch);
  ASSERT_TRUE(refused.ok()) << refused.status();
  ASSERT_EQ(refused->size(), 5u);
  EXPECT_EQ((*refused)[0].id, batch[1].id);
  EXPECT_TRUE(absl::IsInvalidArgument((*refused)[0].status));
  EXPECT_EQ((*refused)[1].id, batch[2].id);
  EXPECT_EQ(ErrorReasonOf((*refused)[1].status),
            ErrorReason::kIdentityMismatch);
  EXPECT_EQ((*refused)[2].id, "m0000002");
  EXPECT_TRUE(absl::IsAlreadyExists((*refused)[2].status));
  EXPECT_EQ((*refused)[3].id, "m0000007");
  EXPECT_EQ(ErrorReasonOf((*refused)[3].status), ErrorReason::kDuplicateId);
  EXPECT_EQ(ErrorReasonOf((*refused)[4].status), ErrorReason::kInvalidId);
  ASSERT_TRUE(load->Commit().ok());
  EXPECT_EQ(index->Stats().count, 11u);  // 5 + 5 + batch[0]
  EXPECT_TRUE(index->Get(batch[0].id).ok());
  EXPECT_TRUE(absl::IsNotFound(index->Get(batch[1].id).status()));
}

TEST(BulkLoad, UpsertReplacesStoredRecords) {
  DescriptorGenerator gen(10);
  std::unique_ptr<Index> index = MemoryIndex();
  ASSERT_TRUE(index->Upsert(gen.Records(0, 5)).ok());
  std::vector<DescriptorRecord> again = gen.Records(0, 5);
  std::unique_ptr<BulkLoad> load = Start(*index, /*upsert=*/true);
  LoadAll(*load, again, 5);
  ASSERT_TRUE(load->Commit().ok());
  EXPECT_EQ(index->Stats().count, 5u);
  EXPECT_EQ(index->Get("m0000003")->descriptor.g, again[3].descriptor.g);
}

TEST(BulkLoad, TheProfileDecidesWhichRecordsAnEmptyIndexTakes) {
  std::unique_ptr<Index> index = MemoryIndex();
  IndexProfile profile{"custom", testing::kVersion, "bin=15,grid=3"};
  ASSERT_TRUE(index->SetProfile(profile).ok());
  DescriptorGenerator gen(11);
  std::unique_ptr<BulkLoad> load = Start(*index);
  absl::StatusOr<std::vector<RefusedRecord>> refused =
      load->Add(gen.Records(0, 3));
  ASSERT_TRUE(refused.ok());
  ASSERT_EQ(refused->size(), 3u);
  EXPECT_EQ(ErrorReasonOf((*refused)[0].status),
            ErrorReason::kIdentityMismatch);
  ASSERT_TRUE(load->Commit().ok());
  EXPECT_EQ(index->Stats().count, 0u);
  EXPECT_FALSE(index->Stats().identity.has_value());
}

TEST(BulkLoad, AnEmptyLoadChangesNothing) {
  std::unique_ptr<Index> index = MemoryIndex();
  std::unique_ptr<BulkLoad> load = Start(*index);
  ASSERT_TRUE(load->Commit().ok());
  EXPECT_EQ(index->Stats().count, 0u);
  EXPECT_EQ(index->Stats().backend.store.last_sequence, 0u);
}

TEST(BulkLoad, DroppingTheLoadCommitsIt) {
  DescriptorGenerator gen(12);
  std::unique_ptr<Index> index = MemoryIndex();
  {
    std::unique_ptr<BulkLoad> load = Start(*index);
    LoadAll(*load, gen.Records(0, 20), 10);
  }
  EXPECT_FALSE(index->Stats().bulk_loading);
  EXPECT_TRUE(index->Search(gen.Next(), SearchOptions{}).ok());
}

// A write fails mid-load (the env's injected I/O error), so the commit
// cannot clear the mark; then the power goes. The next open holds the
// batches that were durable, with normalisers recomputed over them, and
// a load with upsert resumes.
TEST(BulkLoad, AnInterruptedLoadIsFinishedOnOpenAndResumable) {
  MemFileEnv env;
  IndexOptions o = TestOptions();
  o.store.env = &env;
  DescriptorGenerator gen(13, 4);
  const std::vector<DescriptorRecord> records = gen.Records(0, 400);
  const std::vector<DescriptorRecord> first(records.begin(),
                                            records.begin() + 200);
  {
    absl::StatusOr<std::unique_ptr<Index>> index = Index::Open("/db", o);
    ASSERT_TRUE(index.ok()) << index.status();
    ASSERT_TRUE((*index)->Upsert({records[399]}).ok());
    std::unique_ptr<BulkLoad> load = Start(**index);
    LoadAll(*load, first, 100);
    env.FailAppendsAfterForTesting(1);
    EXPECT_FALSE(load->Add(std::vector<DescriptorRecord>(records.begin() + 200,
                                                         records.begin() + 300))
                     .ok());
    EXPECT_FALSE(load->Commit().ok());
  }
  env.FailAppendsAfterForTesting(0);
  env.CrashForTesting(1, /*garbage_in_torn_part=*/true);

  std::unique_ptr<Index> reference = MemoryIndex();
  std::vector<DescriptorRecord> held = first;
  held.push_back(records[399]);
  ASSERT_TRUE(reference->Upsert(held).ok());
  ASSERT_TRUE(reference->RecomputeNormalisers().ok());
  {
    absl::StatusOr<std::unique_ptr<Index>> index = Index::Open("/db", o);
    ASSERT_TRUE(index.ok()) << index.status();
    const IndexStats s = (*index)->Stats();
    EXPECT_TRUE(s.interrupted_load_finished);
    EXPECT_EQ(s.count, 201u);
    EXPECT_EQ(s.normalisers.m_g, reference->Stats().normalisers.m_g);
    EXPECT_EQ(s.normalisers.m_l, reference->Stats().normalisers.m_l);
    const Descriptor q = gen.Next();
    SearchOptions exact;
    exact.exact = true;
    exact.k = 15;
    EXPECT_EQ(Ids(*(*index)->Search(q, exact)),
              Ids(*reference->Search(q, exact)));
    // Resume: everything again, with upsert.
    std::unique_ptr<BulkLoad> load = Start(**index, /*upsert=*/true);
    LoadAll(*load, records, 150);
    ASSERT_TRUE(load->Commit().ok());
    EXPECT_EQ((*index)->Stats().count, 400u);
  }
  absl::StatusOr<std::unique_ptr<Index>> index = Index::Open("/db", o);
  ASSERT_TRUE(index.ok()) << index.status();
  EXPECT_FALSE((*index)->Stats().interrupted_load_finished);  // mark cleared
  EXPECT_EQ((*index)->Stats().count, 400u);
}

}  // namespace
}  // namespace radish::index
