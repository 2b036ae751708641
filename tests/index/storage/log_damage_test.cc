// What a crash can leave is dropped; anything else is refused. LogStore::Open
// and VerifyLogStore read through the same rules (log_reader.h), so each
// damaged directory here is checked against both: Open fails with DATA_LOSS
// naming the file and byte offset and changes no file, and --verify fails
// with the very same message. Each torn tail opens, and --verify reports it
// at the same offset.
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/storage/log_format.h"
#include "index/storage/log_reader.h"
#include "index/storage/log_store.h"
#include "index/storage/log_verify.h"
#include "tests/index/storage/storage_test_files.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
namespace lf = log_format;
using testing::DescriptorGenerator;
using testing::DirFiles;
using ::testing::HasSubstr;
using testing::LogName;
using testing::ReadAll;
using testing::SnapName;
using testing::WriteAll;

constexpr int kPerBatch = 3;

class LogDamageTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::TestDir("radish-log-damage"); }
  void TearDown() override { fs::remove_all(dir_); }

  static LogStoreOptions Options() { return {.compact_log_bytes = 0}; }

  // Appends `batches` batches of kPerBatch items; ends_ gets the current
  // log's size after each.
  void Fill(LogStore* store, int batches) {
    for (int b = 0; b < batches; ++b) {
      ASSERT_TRUE(store->Put(gen_.Records(next_, kPerBatch)).ok());
      next_ += kPerBatch;
      ends_.push_back(store->Stats().log_bytes);
    }
  }
  void Fill(int batches) {
    auto store = LogStore::Open(dir_, Options());
    ASSERT_TRUE(store.ok()) << store.status();
    Fill(store->get(), batches);
  }

  std::string Path(const std::string& name) const {
    return absl::StrCat(dir_, "/", name);
  }

  // Open refuses with DATA_LOSS whose message has every piece of `want`,
  // changing no data file; --verify fails with the same message.
  void ExpectRefused(const std::vector<std::string>& want) {
    const auto before = DirFiles(dir_);
    absl::StatusOr<std::unique_ptr<LogStore>> open =
        LogStore::Open(dir_, Options());
    ASSERT_EQ(open.status().code(), absl::StatusCode::kDataLoss)
        << open.status();
    const std::string message(open.status().message());
    for (const std::string& w : want) EXPECT_THAT(message, HasSubstr(w));
    EXPECT_EQ(DirFiles(dir_), before) << "a refused open changed a file";
    absl::StatusOr<LogVerifyReport> v = VerifyLogStore(dir_);
    ASSERT_TRUE(v.ok()) << v.status();
    EXPECT_FALSE(v->ok());
    EXPECT_THAT(v->problems, ::testing::ElementsAre(message));
    EXPECT_THAT(v->Summary(), HasSubstr("FAILED"));
    EXPECT_EQ(DirFiles(dir_), before) << "--verify changed a file";
  }

  // Open drops a torn tail at `offset` of the newest log and keeps `items`;
  // --verify (run first, on the untouched files) reports the same tail.
  void ExpectTornTail(uint64_t offset, uint64_t items) {
    absl::StatusOr<LogVerifyReport> v = VerifyLogStore(dir_);
    ASSERT_TRUE(v.ok()) << v.status();
    EXPECT_TRUE(v->ok()) << v->Summary();
    EXPECT_TRUE(v->torn_tail) << v->Summary();
    EXPECT_EQ(v->tail_offset, offset) << v->Summary();
    EXPECT_EQ(v->items, items);
    absl::StatusOr<std::unique_ptr<LogStore>> open =
        LogStore::Open(dir_, Options());
    ASSERT_TRUE(open.ok()) << open.status();
    const RecoveryReport rep = (*open)->Stats().recovery;
    EXPECT_TRUE(rep.tail_dropped);
    EXPECT_EQ(rep.tail_offset, offset);
    EXPECT_EQ((*open)->Count(), items);
    // The store writes on after the valid prefix, and that reopens cleanly.
    ASSERT_TRUE((*open)->Put(gen_.Records(1000, 1)).ok());
    open->reset();
    open = LogStore::Open(dir_, Options());
    ASSERT_TRUE(open.ok()) << open.status();
    EXPECT_FALSE((*open)->Stats().recovery.tail_dropped);
    EXPECT_EQ((*open)->Count(), items + 1);
  }

  // Two live logs and no snapshot, as a crash during a compaction (after
  // its new log, before its snapshot) leaves them: wal-1 with `old_batches`
  // batches, wal-2 with `new_batches`.
  void TwoLogs(int old_batches, int new_batches) {
    Fill(old_batches);
    const std::string old_log = ReadAll(Path(LogName(1)));
    {
      auto store = *LogStore::Open(dir_, Options());
      ASSERT_TRUE(store->Compact().ok());
      ends_.clear();
      Fill(store.get(), new_batches);
    }
    fs::remove(Path(SnapName(2)));
    WriteAll(Path(LogName(1)), old_log);
  }

  std::string dir_;
  DescriptorGenerator gen_{41};
  size_t next_ = 0;
  std::vector<uint64_t> ends_;
};

// The reported fault: with the snapshot gone, the store opened with the log's
// items only (Get found them, Stats and Search did not) and --verify failed.
TEST_F(LogDamageTest, DeletedSnapshotIsRefusedNamingIt) {
  {
    auto store = *LogStore::Open(dir_, Options());
    Fill(store.get(), 3);
    ASSERT_TRUE(store->Compact().ok());
    Fill(store.get(), 2);
  }
  fs::remove(Path(SnapName(2)));
  ExpectRefused({Path(SnapName(2)), "is missing", LogName(2)});
}

// No batch since the compaction: the sequence numbers cannot tell, the
// generations can.
TEST_F(LogDamageTest, DeletedSnapshotIsRefusedEvenWithAnEmptyLog) {
  {
    auto store = *LogStore::Open(dir_, Options());
    Fill(store.get(), 3);
    ASSERT_TRUE(store->Compact().ok());
  }
  fs::remove(Path(SnapName(2)));
  ExpectRefused({Path(SnapName(2)), "is missing"});
}

TEST_F(LogDamageTest, DeletedLogOfTheSnapshotIsRefused) {
  {
    auto store = *LogStore::Open(dir_, Options());
    Fill(store.get(), 3);
    ASSERT_TRUE(store->Compact().ok());
    Fill(store.get(), 1);
  }
  fs::remove(Path(LogName(2)));
  ExpectRefused({Path(LogName(2)), "is missing"});
}

// The reported fault: one flipped byte mid-log dropped every batch after it
// as a "torn tail" and --verify said OK.
TEST_F(LogDamageTest, FlippedByteInTheMiddleOfALogIsRefused) {
  Fill(5);
  testing::FlipByte(Path(LogName(1)), ends_[1] + 40);
  ExpectRefused(
      {Path(LogName(1)), absl::StrCat("at byte ", ends_[1]),
       "checksum mismatch",
       absl::StrCat("an intact batch (sequence 4) follows at byte ", ends_[2]),
       "not the torn tail a crash leaves"});
}

TEST_F(LogDamageTest, FlippedLengthFieldIsRefused) {
  Fill(5);
  // The high byte of the second record's length: it now runs past the end.
  testing::FlipByte(Path(LogName(1)), ends_[0] + 3);
  ExpectRefused({absl::StrCat("at byte ", ends_[0]), "exceeds",
                 "an intact batch (sequence 3)"});
}

TEST_F(LogDamageTest, DamagedLogMagicIsRefused) {
  Fill(2);
  testing::FlipByte(Path(LogName(1)), 2);
  ExpectRefused({Path(LogName(1)), "at byte 0", "bad magic"});
}

TEST_F(LogDamageTest, SequenceGapIsRefused) {
  Fill(4);
  // Cut the third batch out: a whole record gone, the framing intact.
  std::string log = ReadAll(Path(LogName(1)));
  log.erase(ends_[1], ends_[2] - ends_[1]);
  WriteAll(Path(LogName(1)), log);
  ExpectRefused({absl::StrCat("at byte ", ends_[1]),
                 "batch sequence 4 does not follow 2: batch 3 is missing"});
}

// A checksum that holds means the bytes were written so: never a torn write,
// even at the very end.
TEST_F(LogDamageTest, AnIntactRecordThatIsNotABatchIsRefusedEvenAtTheEnd) {
  Fill(2);
  std::string record;
  lf::AppendRecord(lf::RecordType::kSnapEnd, std::string(8, '\0'), &record);
  WriteAll(Path(LogName(1)), ReadAll(Path(LogName(1))) + record);
  ExpectRefused({absl::StrCat("at byte ", ends_[1]), "not a batch"});
}

TEST_F(LogDamageTest, DamageInAnOlderLogIsRefused) {
  TwoLogs(3, 2);
  // wal-1 cut inside its last record: a torn tail, but not in the newest.
  const std::string old_log = ReadAll(Path(LogName(1)));
  WriteAll(Path(LogName(1)), old_log.substr(0, old_log.size() - 10));
  ExpectRefused({Path(LogName(1)), "newer logs follow this one"});
}

TEST_F(LogDamageTest, TwoLogsOfAnUnfinishedCompactionOpen) {
  TwoLogs(3, 2);
  auto store = LogStore::Open(dir_, Options());
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ((*store)->Count(), 5u * kPerBatch);
}

// What a crash mid-append leaves, each dropped.
TEST_F(LogDamageTest, HalfARecordHeaderAtTheEndIsATornTail) {
  Fill(3);
  WriteAll(Path(LogName(1)),
           ReadAll(Path(LogName(1))) + std::string("\x40\x00\x00\x00\x12", 5));
  ExpectTornTail(ends_[2], 3 * kPerBatch);
}

TEST_F(LogDamageTest, LastRecordCutShortIsATornTail) {
  Fill(3);
  fs::resize_file(Path(LogName(1)), ends_[2] - 10);
  ExpectTornTail(ends_[1], 2 * kPerBatch);
}

// The last append's size reached the disk and not all of its bytes: a bad
// checksum with nothing after it.
TEST_F(LogDamageTest, LastRecordFailingItsChecksumIsATornTail) {
  Fill(3);
  testing::FlipByte(Path(LogName(1)), ends_[2] - 100);
  ExpectTornTail(ends_[1], 2 * kPerBatch);
}

// A file system that grew the file but wrote none of the append.
TEST_F(LogDamageTest, ZerosAtTheEndAreATornTail) {
  Fill(3);
  WriteAll(Path(LogName(1)),
           ReadAll(Path(LogName(1))) + std::string(4096, '\0'));
  ExpectTornTail(ends_[2], 3 * kPerBatch);
}

// A crash while a compaction created its new log.
TEST_F(LogDamageTest, NewestLogWithHalfItsMagicIsATornTail) {
  Fill(3);
  WriteAll(Path(LogName(2)), std::string(lf::kLogMagic.substr(0, 3)));
  ExpectTornTail(0, 3 * kPerBatch);
}

TEST(PlanLogDir, NamesWhatTheLiveSetMisses) {
  auto missing = [](std::vector<std::string> names) {
    return PlanLogDir("/d", names).missing;
  };
  EXPECT_EQ(missing({}), "");
  EXPECT_EQ(missing({"LOCK", LogName(1)}), "");
  EXPECT_EQ(missing({SnapName(4), LogName(4), LogName(5)}), "");
  EXPECT_THAT(missing({LogName(3)}),
              HasSubstr(absl::StrCat("/d/", SnapName(3), " is missing")));
  EXPECT_THAT(missing({SnapName(2), LogName(3)}),
              HasSubstr(absl::StrCat("/d/", SnapName(3), " is missing")));
  EXPECT_THAT(missing({SnapName(2), LogName(3)}),
              HasSubstr(absl::StrCat(LogName(2), ", which would continue")));
  EXPECT_THAT(missing({SnapName(2)}),
              HasSubstr(absl::StrCat("/d/", LogName(2), " is missing")));
  EXPECT_THAT(missing({LogName(1), LogName(3)}),
              HasSubstr(absl::StrCat("/d/", LogName(2), " is missing between ",
                                     LogName(1))));
}

TEST(PlanLogDir, SortsLiveFromLeftovers) {
  const LogDirPlan plan =
      PlanLogDir("/d", {LogName(3), SnapName(2), "LOCK", LogName(2),
                        SnapName(3), "snap-x.snap.tmp", "README"});
  EXPECT_EQ(plan.snapshot, 3u);
  EXPECT_EQ(plan.logs, std::vector<uint64_t>{3});
  EXPECT_THAT(plan.superseded,
              ::testing::UnorderedElementsAre(SnapName(2), LogName(2)));
  EXPECT_EQ(plan.temporary, std::vector<std::string>{"snap-x.snap.tmp"});
  EXPECT_TRUE(CheckLogDirPlan(plan).ok());
}

}  // namespace
}  // namespace radish::index
