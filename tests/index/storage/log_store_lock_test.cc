// The data directory belongs to one store at a time (its LOCK file, flock'ed
// and naming the holder's pid) and to its owner (files 0600, directories
// 0700). Two servers on one directory used to both acknowledge inserts and
// leave a directory that refused to open.
#include <unistd.h>

#include <filesystem>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/storage/log_store.h"
#include "index/storage/log_verify.h"
#include "index/storage/mem_file_env.h"
#include "tests/index/storage/storage_test_files.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using testing::DescriptorGenerator;
using testing::DirFiles;
using ::testing::HasSubstr;

constexpr LogStoreOptions kNoCompaction = {.compact_log_bytes = 0};

class LogStoreLockTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::TestDir("radish-log-lock"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(LogStoreLockTest, SecondOpenIsRefusedAndChangesNothing) {
  DescriptorGenerator gen(51);
  auto first = LogStore::Open(dir_, kNoCompaction);
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_TRUE((*first)->Put(gen.Records(0, 5)).ok());
  const std::string pid = absl::StrCat(::getpid());
  EXPECT_EQ(testing::ReadAll(dir_ + "/LOCK"), pid + "\n");
  // A leftover a successful open would delete.
  testing::WriteAll(dir_ + "/snap-00000000000000000002.snap.tmp", "partial");
  const auto before = DirFiles(dir_, /*with_lock=*/true);

  auto second = LogStore::Open(dir_, kNoCompaction);
  ASSERT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition)
      << second.status();
  EXPECT_THAT(second.status().message(),
              HasSubstr(absl::StrCat("data directory ", dir_,
                                     " is locked by pid ", pid)));
  EXPECT_THAT(second.status().message(),
              HasSubstr("is another radish-index running?"));
  EXPECT_EQ(DirFiles(dir_, /*with_lock=*/true), before);

  // The first store is unharmed; once it is closed the directory opens.
  ASSERT_TRUE((*first)->Put(gen.Records(5, 5)).ok());
  first->reset();
  auto third = LogStore::Open(dir_, kNoCompaction);
  ASSERT_TRUE(third.ok()) << third.status();
  EXPECT_EQ((*third)->Count(), 10u);
  EXPECT_FALSE(fs::exists(dir_ + "/snap-00000000000000000002.snap.tmp"));
}

// --verify and --salvage hold the lock shared while they read: a server
// cannot start meanwhile, and its message does not blame the last server's
// pid, which the LOCK file still names.
TEST_F(LogStoreLockTest, AReaderHoldingTheLockIsNotBlamedOnAStalePid) {
  { ASSERT_TRUE(LogStore::Open(dir_, kNoCompaction).ok()); }
  testing::WriteAll(dir_ + "/LOCK", "999999999\n");  // above any pid_max
  absl::StatusOr<std::unique_ptr<FileLock>> reader =
      FileEnv::Posix()->LockFile(dir_ + "/LOCK", FileEnv::LockMode::kShared);
  ASSERT_TRUE(reader.ok()) << reader.status();
  ASSERT_NE(*reader, nullptr);
  auto open = LogStore::Open(dir_, kNoCompaction);
  EXPECT_EQ(open.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(open.status().message(),
              HasSubstr("LOCK names pid 999999999, which is not running"));
  reader->reset();
  EXPECT_TRUE(LogStore::Open(dir_, kNoCompaction).ok());
}

TEST(LogStoreMemLock, SecondOpenIsRefusedInMemoryToo) {
  MemFileEnv env;
  auto first = LogStore::Open("/db", {.env = &env, .compact_log_bytes = 0});
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(LogStore::Open("/db", {.env = &env, .compact_log_bytes = 0})
                .status()
                .code(),
            absl::StatusCode::kFailedPrecondition);
  first->reset();
  EXPECT_TRUE(
      LogStore::Open("/db", {.env = &env, .compact_log_bytes = 0}).ok());
}

// --verify reads a directory a running server holds, changes nothing, and
// says the directory is in use.
TEST_F(LogStoreLockTest, VerifyChecksALockedDirectoryReadOnly) {
  DescriptorGenerator gen(52);
  auto store = *LogStore::Open(dir_, kNoCompaction);
  ASSERT_TRUE(store->Put(gen.Records(0, 7)).ok());
  const auto before = DirFiles(dir_, /*with_lock=*/true);
  absl::StatusOr<LogVerifyReport> r = VerifyLogStore(dir_);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->ok()) << r->Summary();
  EXPECT_EQ(r->items, 7u);
  EXPECT_EQ(r->in_use, absl::StrCat("locked by pid ", ::getpid()));
  EXPECT_THAT(r->Summary(), HasSubstr("the directory is in use"));
  EXPECT_EQ(DirFiles(dir_, /*with_lock=*/true), before);
  EXPECT_TRUE(store->Put(gen.Records(7, 1)).ok());
}

TEST_F(LogStoreLockTest, VerifyOfAnUnlockedDirectoryCreatesNoLock) {
  DescriptorGenerator gen(53);
  {
    ASSERT_TRUE(
        (*LogStore::Open(dir_, kNoCompaction))->Put(gen.Records(0, 2)).ok());
  }
  fs::remove(dir_ + "/LOCK");
  absl::StatusOr<LogVerifyReport> r = VerifyLogStore(dir_);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->ok()) << r->Summary();
  EXPECT_TRUE(r->in_use.empty());
  EXPECT_FALSE(fs::exists(dir_ + "/LOCK"));
}

constexpr fs::perms kGroupOrOthers =
    fs::perms::group_all | fs::perms::others_all;

TEST_F(LogStoreLockTest, FilesAreTheOwnersOnly) {
  DescriptorGenerator gen(54);
  {
    auto store = *LogStore::Open(dir_, kNoCompaction);
    ASSERT_TRUE(store->Put(gen.Records(0, 4)).ok());
    ASSERT_TRUE(store->Compact().ok());
    ASSERT_TRUE(store->Put(gen.Records(4, 4)).ok());
  }
  EXPECT_EQ(fs::status(dir_).permissions() & kGroupOrOthers, fs::perms::none);
  EXPECT_EQ(fs::status(dir_).permissions() & fs::perms::owner_all,
            fs::perms::owner_all);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    ++files;
    EXPECT_EQ(
        e.status().permissions() & (kGroupOrOthers | fs::perms::owner_exec),
        fs::perms::none)
        << e.path();
  }
  EXPECT_EQ(files, 3);  // LOCK, the snapshot, the log
}

// An operator who opened the directory up (say, for a backup agent's group)
// keeps it so.
TEST_F(LogStoreLockTest, ExistingDirectoryKeepsItsMode) {
  fs::create_directories(dir_);
  const fs::perms opened =
      fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec;
  fs::permissions(dir_, opened);
  { ASSERT_TRUE(LogStore::Open(dir_, kNoCompaction).ok()); }
  EXPECT_EQ(fs::status(dir_).permissions(), opened);
}

}  // namespace
}  // namespace radish::index
