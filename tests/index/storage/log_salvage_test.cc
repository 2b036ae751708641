// SalvageLogStore (radish-index --salvage): every intact record of a
// directory that refuses to open goes to a fresh one, the damaged directory
// is not changed, and the report names each loss by file and offset.
#include "index/storage/log_salvage.h"

#include <filesystem>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/storage/log_store.h"
#include "index/storage/mem_file_env.h"
#include "tests/index/storage/storage_test_files.h"
#include "tests/index/storage/store_contents.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using testing::Content;
using testing::DescriptorGenerator;
using testing::DirFiles;
using testing::ExpectSame;
using ::testing::HasSubstr;
using testing::LogName;
using testing::SnapName;

constexpr LogStoreOptions kNoCompaction = {.compact_log_bytes = 0};

// What the store in `dir` holds.
Content ContentOf(const std::string& dir) {
  auto store = LogStore::Open(dir, kNoCompaction);
  EXPECT_TRUE(store.ok()) << store.status();
  if (!store.ok()) return {};
  return testing::ContentOf(**store);
}

class LogSalvageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TestDir("radish-salvage-from");
    to_ = testing::TestDir("radish-salvage-to");
  }
  void TearDown() override {
    fs::remove_all(dir_);
    fs::remove_all(to_);
  }

  // `batches` batches of 4 items into `store`; want_ follows, ends_ gets
  // the log's size after each.
  void Fill(LogStore* store, int batches) {
    for (int b = 0; b < batches; ++b) {
      auto batch = gen_.Records(next_, 4);
      next_ += 4;
      ASSERT_TRUE(store->Put(batch).ok());
      for (auto& r : batch) want_[r.id] = r;
      batches_.push_back(batch);
      ends_.push_back(store->Stats().log_bytes);
    }
  }

  SalvageReport SalvageOrDie() {
    const auto before = DirFiles(dir_, /*with_lock=*/true);
    absl::StatusOr<SalvageReport> r = SalvageLogStore(dir_, to_);
    EXPECT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(DirFiles(dir_, /*with_lock=*/true), before)
        << "salvage changed the damaged directory";
    if (r.ok()) {
      EXPECT_TRUE(r->verified) << r->Summary();
    }
    return r.ok() ? *r : SalvageReport{};
  }

  std::string dir_, to_;
  DescriptorGenerator gen_{61};
  size_t next_ = 0;
  Content want_;
  std::vector<std::vector<DescriptorRecord>> batches_;
  std::vector<uint64_t> ends_;
};

TEST_F(LogSalvageTest, CopiesAHealthyDirectoryWhole) {
  {
    auto store = *LogStore::Open(dir_, kNoCompaction);
    Fill(store.get(), 3);
    ASSERT_TRUE(store->Delete({testing::IdOf(1)}).ok());
    want_.erase(testing::IdOf(1));
    WriteBatch meta;
    meta.meta = {{"normaliser", "state"}};
    ASSERT_TRUE(store->Write(meta).ok());
    ASSERT_TRUE(store->Compact().ok());
    Fill(store.get(), 2);
  }
  const SalvageReport r = SalvageOrDie();
  EXPECT_TRUE(r.lossless()) << r.Summary();
  EXPECT_EQ(r.items, want_.size());
  EXPECT_EQ(r.meta, 1u);
  EXPECT_THAT(r.Summary(), HasSubstr("nothing lost"));
  ExpectSame(ContentOf(to_), want_);
  EXPECT_EQ((*LogStore::Open(to_, kNoCompaction))->GetMeta("normaliser"),
            "state");
}

// The reported fault: a flipped byte mid-log. One batch is lost, named by
// file and offset; every batch after it is kept.
TEST_F(LogSalvageTest, FlippedByteLosesOnlyItsBatch) {
  {
    auto store = *LogStore::Open(dir_, kNoCompaction);
    Fill(store.get(), 5);
  }
  testing::FlipByte(dir_ + "/" + LogName(1), ends_[1] + 50);
  ASSERT_EQ(LogStore::Open(dir_, kNoCompaction).status().code(),
            absl::StatusCode::kDataLoss);
  const SalvageReport r = SalvageOrDie();
  EXPECT_FALSE(r.lossless());
  ASSERT_EQ(r.damage.size(), 1u) << r.Summary();
  EXPECT_EQ(r.damage[0].path, dir_ + "/" + LogName(1));
  EXPECT_EQ(r.damage[0].offset, ends_[1]);
  EXPECT_EQ(r.damage[0].bytes, ends_[2] - ends_[1]);
  EXPECT_EQ(r.bytes_lost, ends_[2] - ends_[1]);
  EXPECT_EQ(r.batches, 4u);
  EXPECT_THAT(r.Summary(), HasSubstr(absl::StrCat(
                               "LOST: ", dir_, "/", LogName(1), " at byte ",
                               ends_[1], ", ", ends_[2] - ends_[1], " bytes")));
  for (const auto& item : batches_[2]) want_.erase(item.id);
  ExpectSame(ContentOf(to_), want_);
}

// Every batch of puts names the descriptor identity, so losing the first
// batch of a log (which once alone named it) loses only that batch.
TEST_F(LogSalvageTest, FirstBatchLostKeepsTheRest) {
  {
    auto store = *LogStore::Open(dir_, kNoCompaction);
    Fill(store.get(), 3);
  }
  testing::FlipByte(dir_ + "/" + LogName(1), 8 + 60);
  const SalvageReport r = SalvageOrDie();
  ASSERT_EQ(r.damage.size(), 1u) << r.Summary();
  EXPECT_EQ(r.damage[0].offset, 8u);
  EXPECT_EQ(r.damage[0].batches, 1u);
  EXPECT_EQ(r.items, 8u) << r.Summary();
  for (const auto& item : batches_[0]) want_.erase(item.id);
  ExpectSame(ContentOf(to_), want_);
}

// The reported fault: a deleted snapshot. The logs' batches are kept and
// the batches the snapshot held are counted as lost.
TEST_F(LogSalvageTest, DeletedSnapshotKeepsTheLogs) {
  {
    auto store = *LogStore::Open(dir_, kNoCompaction);
    Fill(store.get(), 3);
    ASSERT_TRUE(store->Compact().ok());
    Fill(store.get(), 2);
  }
  fs::remove(dir_ + "/" + SnapName(2));
  const SalvageReport r = SalvageOrDie();
  EXPECT_EQ(r.batches, 2u);
  EXPECT_EQ(r.batches_lost, 3u) << r.Summary();
  EXPECT_THAT(r.Summary(), HasSubstr(SnapName(2) + " is missing"));
  EXPECT_THAT(r.Summary(), HasSubstr("batches 1..3 are missing"));
  Content kept;
  for (size_t b = 3; b < 5; ++b) {
    for (const auto& item : batches_[b]) kept[item.id] = item;
  }
  ExpectSame(ContentOf(to_), kept);
}

// A snapshot of several item records with one damaged: that record's items
// are lost, the rest and the log after it are kept.
TEST_F(LogSalvageTest, DamagedSnapshotRecordLosesOnlyItsItems) {
  {
    auto store = *LogStore::Open(dir_, kNoCompaction);
    // About 2.2 KB an item: 2,400 items make more than one 4 MiB record.
    for (int b = 0; b < 24; ++b) {
      auto batch = gen_.Records(next_, 100);
      next_ += 100;
      ASSERT_TRUE(store->Put(batch).ok());
      for (auto& r : batch) want_[r.id] = r;
    }
    ASSERT_TRUE(store->Compact().ok());
    Fill(store.get(), 1);
  }
  const std::string snap = dir_ + "/" + SnapName(2);
  testing::FlipByte(snap, 1000);  // inside the first item record
  const SalvageReport r = SalvageOrDie();
  ASSERT_EQ(r.damage.size(), 2u) << r.Summary();  // the record, the count
  EXPECT_EQ(r.damage[0].path, snap);
  EXPECT_GT(r.snapshot_items, 0u);
  EXPECT_EQ(r.snapshot_items + r.items_lost, 2400u) << r.Summary();
  EXPECT_EQ(r.items, want_.size() - r.items_lost);
  const Content got = ContentOf(to_);
  EXPECT_EQ(got.size(), r.items);
  for (const auto& [id, rec] : got) {
    EXPECT_EQ(rec.descriptor.l, want_.at(id).descriptor.l) << id;
  }
  for (const auto& item : batches_.back()) EXPECT_TRUE(got.contains(item.id));
}

// A crash's torn tail was never acknowledged: reported, not lost.
TEST_F(LogSalvageTest, TornTailIsNotALoss) {
  {
    auto store = *LogStore::Open(dir_, kNoCompaction);
    Fill(store.get(), 2);
  }
  fs::resize_file(dir_ + "/" + LogName(1), ends_[1] - 5);
  const SalvageReport r = SalvageOrDie();
  EXPECT_TRUE(r.lossless()) << r.Summary();
  EXPECT_TRUE(r.torn_tail);
  EXPECT_EQ(r.tail.offset, ends_[0]);
  EXPECT_EQ(r.items, 4u);
}

TEST_F(LogSalvageTest, RefusesATargetThatIsNotNew) {
  {
    auto store = *LogStore::Open(dir_, kNoCompaction);
    Fill(store.get(), 1);
  }
  EXPECT_EQ(SalvageLogStore(dir_, dir_).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SalvageLogStore(dir_, dir_ + "/inside").status().code(),
            absl::StatusCode::kInvalidArgument);
  fs::create_directories(to_);
  testing::WriteAll(to_ + "/something", "x");
  absl::StatusOr<SalvageReport> r = SalvageLogStore(dir_, to_);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(r.status().message(), HasSubstr("is not empty"));
}

TEST_F(LogSalvageTest, RefusesADirectoryAServerHolds) {
  auto store = *LogStore::Open(dir_, kNoCompaction);
  Fill(store.get(), 1);
  absl::StatusOr<SalvageReport> r = SalvageLogStore(dir_, to_);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(r.status().message(), HasSubstr("is locked by pid"));
  EXPECT_FALSE(fs::exists(to_));
}

}  // namespace
}  // namespace radish::index
