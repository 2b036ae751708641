// The real radish-index refuses what would lose data (issue 18): a second
// server on a directory in use, a deleted snapshot, a flipped byte mid-log.
// Each used to start (or keep running) and lose or hide acknowledged items.
// Now the server exits non-zero naming the file, `--verify` fails alike, and
// `--salvage` copies what is intact into a new directory. Also: the files a
// server creates are its user's only.
#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "radish/v1/index.grpc.pb.h"
#include "tests/services/index/index_process.h"
#include "tests/services/index/index_test_util.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::IndexProcess;
using testing::ReadAll;

v1::InsertRequest Item(int i) {
  std::mt19937 rng(static_cast<uint32_t>(i) + 4242);
  v1::InsertRequest r =
      testing::InsertOf(absl::StrCat("d", i), testing::RandomDescriptor(rng));
  (*r.mutable_metadata())["i"] = std::to_string(i);
  return r;
}

// Items [from, to) on one stream, or one stream each (one batch each).
void Insert(v1::Index::Stub* stub, int from, int to, bool one_per_stream) {
  std::vector<v1::InsertRequest> requests;
  auto send = [&] {
    std::vector<v1::InsertResponse> responses;
    ASSERT_TRUE(testing::InsertStream(stub, requests, &responses).ok());
    ASSERT_EQ(responses.size(), requests.size());
    for (const auto& r : responses) {
      EXPECT_FALSE(r.has_error()) << r.id() << ": " << r.error().message();
    }
    requests.clear();
  };
  for (int i = from; i < to; ++i) {
    requests.push_back(Item(i));
    if (one_per_stream) send();
  }
  if (!requests.empty()) send();
}

uint64_t Count(v1::Index::Stub* stub) {
  grpc::ClientContext ctx;
  v1::StatsResponse stats;
  EXPECT_TRUE(stub->Stats(&ctx, {}, &stats).ok());
  return stats.count();
}

// Item i is stored as sent (true), or absent (false); anything else fails.
bool Stored(v1::Index::Stub* stub, int i) {
  const v1::InsertRequest want = Item(i);
  grpc::ClientContext ctx;
  v1::GetRequest get;
  get.set_id(want.id());
  v1::GetResponse got;
  const grpc::Status s = stub->Get(&ctx, get, &got);
  if (s.error_code() == grpc::StatusCode::NOT_FOUND) return false;
  EXPECT_TRUE(s.ok()) << want.id() << ": " << s.error_message();
  EXPECT_TRUE(testing::SameBits(got.record().global(), want.record().global()))
      << want.id();
  EXPECT_TRUE(testing::SameBits(got.record().local(), want.record().local()))
      << want.id();
  return s.ok();
}

std::map<std::string, std::string> Files(const std::string& dir,
                                         bool with_lock) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (with_lock || name != "LOCK") files[name] = ReadAll(e.path().string());
  }
  return files;
}

std::string OnlyFileEndingIn(const std::string& dir, const std::string& ext) {
  std::string found;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ext) {
      EXPECT_TRUE(found.empty()) << "two " << ext << " files in " << dir;
      found = e.path().string();
    }
  }
  return found;
}

class IndexDataDir : public ::testing::Test {
 protected:
  void SetUp() override {
    // Normal paths: the messages checked below name them as salvage does.
    const std::string base =
        fs::path(absl::StrCat(::testing::TempDir(), "/index_data_dir_",
                              getpid(), "_",
                              ::testing::UnitTest::GetInstance()
                                  ->current_test_info()
                                  ->name()))
            .lexically_normal()
            .string();
    data_ = base + "/data";
    salvaged_ = base + "/salvaged";
    log_ = base + ".log";
    fs::remove_all(base);
    fs::create_directories(base);
    base_ = base;
  }
  void TearDown() override { fs::remove_all(base_); }

  // Runs radish-index with `flags`; returns its exit code, output in *out.
  int Run(std::vector<std::string> flags, std::string* out) {
    flags.insert(flags.begin(), RADISH_INDEX_BIN);
    return testing::RunCommand(flags, out);
  }

  // A server on data_ that must refuse to start: its exit code and log.
  int StartRefused(std::string* log) {
    const std::string path = log_ + ".refused";
    IndexProcess server(RADISH_INDEX_BIN, data_, path);
    const std::optional<int> code =
        server.process().Wait(std::chrono::seconds(60));
    *log = ReadAll(path);
    return code.value_or(-1);
  }

  void Stop(IndexProcess& server) {
    server.process().Signal(SIGTERM);
    EXPECT_EQ(server.process().Wait(std::chrono::seconds(30)), 0)
        << ReadAll(log_);
  }

  std::string base_, data_, salvaged_, log_;
};

TEST_F(IndexDataDir, SecondServerOnADirectoryInUseExitsAndChangesNothing) {
  IndexProcess first(RADISH_INDEX_BIN, data_, log_);
  ASSERT_TRUE(first.WaitHealthy()) << ReadAll(log_);
  Insert(first.stub(), 0, 20, /*one_per_stream=*/false);
  const auto before = Files(data_, /*with_lock=*/true);
  EXPECT_EQ(ReadAll(data_ + "/LOCK"),
            absl::StrCat(first.process().pid(), "\n"));

  std::string log;
  EXPECT_EQ(StartRefused(&log), 1) << log;
  EXPECT_THAT(log, HasSubstr(absl::StrCat("data directory ", data_,
                                          " is locked by pid ",
                                          first.process().pid())));
  EXPECT_THAT(log, HasSubstr("is another radish-index running?"));
  EXPECT_EQ(Files(data_, /*with_lock=*/true), before);

  // The first server never noticed; --verify still reads the directory.
  Insert(first.stub(), 20, 30, /*one_per_stream=*/false);
  EXPECT_EQ(Count(first.stub()), 30u);
  std::string out;
  EXPECT_EQ(Run({"--verify", "--data=" + data_}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("the directory is in use (locked by pid"));
  EXPECT_THAT(out, HasSubstr("30 items stored"));
  // Salvage reads only a directory no server writes.
  EXPECT_EQ(
      Run({"--salvage", "--data=" + data_, "--salvage_to=" + salvaged_}, &out),
      1)
      << out;
  EXPECT_THAT(out, HasSubstr("is locked by pid"));
  Stop(first);

  // Files and directories are the user's only (the umask cannot widen them).
  EXPECT_EQ(fs::status(data_).permissions() &
                (fs::perms::group_all | fs::perms::others_all),
            fs::perms::none);
  for (const auto& e : fs::directory_iterator(data_)) {
    EXPECT_EQ(e.status().permissions() &
                  (fs::perms::group_all | fs::perms::others_all),
              fs::perms::none)
        << e.path();
  }
  IndexProcess again(RADISH_INDEX_BIN, data_, log_);
  ASSERT_TRUE(again.WaitHealthy()) << ReadAll(log_);
  EXPECT_EQ(Count(again.stub()), 30u);
  Stop(again);
}

TEST_F(IndexDataDir, DeletedSnapshotRefusesToStartAndSalvageKeepsTheLogs) {
  {
    // About 2.3 KB an item: a compaction every ~30 items.
    IndexProcess server(RADISH_INDEX_BIN, data_, log_,
                        {"--compact_log_bytes=65536"});
    ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log_);
    Insert(server.stub(), 0, 100, /*one_per_stream=*/false);
    EXPECT_EQ(Count(server.stub()), 100u);
    Stop(server);
  }
  {
    // The last five after a restart with the default threshold: no
    // compaction can take them into the snapshot (compactions run in the
    // background, so one may have taken the first server's last items).
    IndexProcess server(RADISH_INDEX_BIN, data_, log_);
    ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log_);
    Insert(server.stub(), 100, 105, /*one_per_stream=*/true);
    EXPECT_EQ(Count(server.stub()), 105u);
    Stop(server);
  }
  const std::string snap = OnlyFileEndingIn(data_, ".snap");
  ASSERT_FALSE(snap.empty());
  fs::remove(snap);
  const auto before = Files(data_, /*with_lock=*/false);

  std::string log;
  EXPECT_EQ(StartRefused(&log), 1) << log;
  EXPECT_THAT(log, HasSubstr("DATA_LOSS"));
  EXPECT_THAT(log, HasSubstr(snap + " is missing"));
  EXPECT_EQ(Files(data_, /*with_lock=*/false), before);
  std::string out;
  EXPECT_EQ(Run({"--verify", "--data=" + data_}, &out), 1) << out;
  EXPECT_THAT(out, HasSubstr(snap + " is missing"));
  EXPECT_THAT(out, HasSubstr("FAILED"));

  EXPECT_EQ(
      Run({"--salvage", "--data=" + data_, "--salvage_to=" + salvaged_}, &out),
      3)
      << out;
  EXPECT_THAT(out, HasSubstr(snap + " is missing"));
  EXPECT_THAT(out, HasSubstr("(verified OK)"));
  EXPECT_EQ(Files(data_, /*with_lock=*/false), before);
  IndexProcess server(RADISH_INDEX_BIN, salvaged_, log_);
  ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log_);
  // What the logs held after the last compaction, the five last among it.
  const uint64_t kept = Count(server.stub());
  EXPECT_THAT(out, HasSubstr(absl::StrCat("wrote ", kept, " items")));
  EXPECT_GE(kept, 5u);
  EXPECT_LT(kept, 105u);
  for (int i = 100; i < 105; ++i) EXPECT_TRUE(Stored(server.stub(), i)) << i;
  Stop(server);
}

TEST_F(IndexDataDir, FlippedByteMidLogRefusesToStartAndSalvageLosesOneItem) {
  {
    IndexProcess server(RADISH_INDEX_BIN, data_, log_,
                        {"--compact_log_bytes=0"});
    ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log_);
    Insert(server.stub(), 0, 10, /*one_per_stream=*/true);
    Stop(server);
  }
  const std::string wal = OnlyFileEndingIn(data_, ".log");
  {
    // Inside the first batch (one item of some 2.3 KB), at byte 8.
    std::string bytes = ReadAll(wal);
    bytes[8 + 9 + 100] ^= 0x20;
    std::ofstream(wal, std::ios::binary | std::ios::trunc) << bytes;
  }
  const auto before = Files(data_, /*with_lock=*/false);

  std::string log;
  EXPECT_EQ(StartRefused(&log), 1) << log;
  EXPECT_THAT(log, HasSubstr("DATA_LOSS"));
  EXPECT_THAT(log, HasSubstr(wal + " is damaged at byte 8: checksum mismatch"));
  EXPECT_EQ(Files(data_, /*with_lock=*/false), before);
  std::string out;
  EXPECT_EQ(Run({"--verify", "--data=" + data_}, &out), 1) << out;
  EXPECT_THAT(out, HasSubstr(wal + " is damaged at byte 8: checksum mismatch"));

  EXPECT_EQ(
      Run({"--salvage", "--data=" + data_, "--salvage_to=" + salvaged_}, &out),
      3)
      << out;
  EXPECT_THAT(out, HasSubstr("LOST: " + wal + " at byte 8, "));
  EXPECT_THAT(out, HasSubstr("wrote 9 items"));
  EXPECT_EQ(Files(data_, /*with_lock=*/false), before);
  // Salvaging again into the now full directory is refused.
  std::string again;
  EXPECT_EQ(Run({"--salvage", "--data=" + data_, "--salvage_to=" + salvaged_},
                &again),
            1)
      << again;
  EXPECT_THAT(again, HasSubstr("is not empty"));

  IndexProcess server(RADISH_INDEX_BIN, salvaged_, log_);
  ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log_);
  EXPECT_EQ(Count(server.stub()), 9u);
  EXPECT_FALSE(Stored(server.stub(), 0));
  for (int i = 1; i < 10; ++i) EXPECT_TRUE(Stored(server.stub(), i)) << i;
  Stop(server);
}

TEST_F(IndexDataDir, SalvageFlagsGoTogether) {
  std::string out;
  EXPECT_EQ(Run({"--salvage", "--data=" + data_}, &out), 2) << out;
  EXPECT_EQ(Run({"--salvage_to=" + salvaged_, "--data=" + data_}, &out), 2)
      << out;
  EXPECT_EQ(Run({"--salvage", "--verify", "--data=" + data_,
                 "--salvage_to=" + salvaged_},
                &out),
            2)
      << out;
  EXPECT_FALSE(fs::exists(salvaged_));
}

}  // namespace
}  // namespace radish
