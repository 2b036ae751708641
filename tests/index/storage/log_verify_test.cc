// VerifyLogStore (radish-index --verify) on real directories: it passes what
// the store wrote, reports a torn tail without failing, fails real damage,
// and never changes a byte.
#include "index/storage/log_verify.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/storage/log_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using testing::DescriptorGenerator;
using ::testing::HasSubstr;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    files[e.path().filename().string()] = ReadAll(e.path());
  }
  return files;
}

void FlipByte(const fs::path& p, std::streamoff at) {
  std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(at);
  char c = 0;
  f.get(c);
  f.seekp(at);
  f.put(static_cast<char>(c ^ 0x5a));
}

fs::path OnlyFile(const std::string& dir, const std::string& ext) {
  fs::path found;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ext) {
      EXPECT_TRUE(found.empty()) << "two " << ext << " files";
      found = e.path();
    }
  }
  return found;
}

class LogVerifyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        (fs::temp_directory_path() /
         absl::StrCat(
             "radish-log-verify-", ::getpid(), "-",
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
            .string();
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // 5 batches of 10, a delete, optionally a compaction, then 2 more batches.
  void Fill(bool compact) {
    DescriptorGenerator gen(31);
    auto store = *LogStore::Open(dir_, {.compact_log_bytes = 0});
    for (int b = 0; b < 5; ++b)
      ASSERT_TRUE(store->Put(gen.Records(b * 10, 10)).ok());
    ASSERT_TRUE(store->Delete({testing::IdOf(3)}).ok());
    if (compact) {
      ASSERT_TRUE(store->Compact().ok());
    }
    for (int b = 5; b < 7; ++b)
      ASSERT_TRUE(store->Put(gen.Records(b * 10, 10)).ok());
    count_ = store->Count();
  }

  LogVerifyReport VerifyOrDie() {
    absl::StatusOr<LogVerifyReport> r = VerifyLogStore(dir_);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? *r : LogVerifyReport{};
  }

  std::string dir_;
  uint64_t count_ = 0;
};

TEST_F(LogVerifyTest, PassesWhatTheStoreWroteAndCountsIt) {
  Fill(/*compact=*/false);
  const auto before = Snapshot(dir_);
  LogVerifyReport r = VerifyOrDie();
  EXPECT_TRUE(r.ok()) << r.Summary();
  EXPECT_EQ(r.items, count_);
  EXPECT_EQ(r.items, 69u);
  EXPECT_EQ(r.batches, 8u);
  EXPECT_EQ(r.puts, 70u);
  EXPECT_EQ(r.deletes, 1u);
  EXPECT_EQ(r.last_sequence, 8u);
  EXPECT_FALSE(r.torn_tail);
  EXPECT_THAT(r.Summary(), HasSubstr("OK"));
  EXPECT_EQ(Snapshot(dir_), before);  // read-only
}

TEST_F(LogVerifyTest, PassesASnapshotPlusLog) {
  Fill(/*compact=*/true);
  LogVerifyReport r = VerifyOrDie();
  EXPECT_TRUE(r.ok()) << r.Summary();
  EXPECT_GT(r.snapshot_generation, 0u);
  EXPECT_EQ(r.snapshot_items, 49u);
  EXPECT_EQ(r.batches, 2u);
  EXPECT_EQ(r.items, count_);
  EXPECT_EQ(r.last_sequence, 8u);
}

TEST_F(LogVerifyTest, ReportsATornTailWithoutFailingOrTruncating) {
  Fill(/*compact=*/false);
  const fs::path log = OnlyFile(dir_, ".log");
  {
    std::ofstream out(log, std::ios::app | std::ios::binary);
    out.write("\x40\x00\x00\x00\x12", 5);
  }
  const auto before = Snapshot(dir_);
  LogVerifyReport r = VerifyOrDie();
  EXPECT_TRUE(r.ok()) << r.Summary();
  EXPECT_TRUE(r.torn_tail);
  EXPECT_EQ(r.tail_bytes, 5u);
  EXPECT_EQ(r.items, count_);
  EXPECT_THAT(r.Summary(), HasSubstr("torn tail of 5 bytes"));
  EXPECT_EQ(Snapshot(dir_), before);
}

TEST_F(LogVerifyTest, FailsADamagedSnapshot) {
  Fill(/*compact=*/true);
  FlipByte(OnlyFile(dir_, ".snap"), 200);
  LogVerifyReport r = VerifyOrDie();
  EXPECT_FALSE(r.ok());
  EXPECT_THAT(r.Summary(), HasSubstr("PROBLEM: " + dir_ + "/snap-"));
  EXPECT_THAT(r.Summary(), HasSubstr("FAILED"));
  // The store agrees: it refuses to open.
  EXPECT_EQ(LogStore::Open(dir_, {.compact_log_bytes = 0}).status().code(),
            absl::StatusCode::kDataLoss);
}

TEST_F(LogVerifyTest, FailsDamageInALogThatNewerLogsFollow) {
  Fill(/*compact=*/false);
  const fs::path old_log = OnlyFile(dir_, ".log");
  fs::copy_file(old_log, old_log.string() + ".keep");
  {
    // Two logs: the compaction's new one, and the old one put back below.
    auto store = *LogStore::Open(dir_, {.compact_log_bytes = 0});
    ASSERT_TRUE(store->Compact().ok());
  }
  fs::remove(OnlyFile(dir_, ".snap"));
  fs::rename(old_log.string() + ".keep", old_log);
  ASSERT_TRUE(VerifyOrDie().ok());
  FlipByte(old_log, 40);
  LogVerifyReport r = VerifyOrDie();
  EXPECT_FALSE(r.ok()) << r.Summary();
  EXPECT_THAT(r.Summary(), HasSubstr("newer logs follow"));
  EXPECT_EQ(LogStore::Open(dir_, {.compact_log_bytes = 0}).status().code(),
            absl::StatusCode::kDataLoss);
}

TEST_F(LogVerifyTest, AMissingDirectoryIsAnError) {
  EXPECT_FALSE(VerifyLogStore(dir_ + "/nope").ok());
}

}  // namespace
}  // namespace radish::index
