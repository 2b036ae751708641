#include "index/storage/log_store.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/storage/mem_file_env.h"
#include "index/storage/memory_store.h"
#include "tests/index/storage/store_contents.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using testing::DescriptorGenerator;

using testing::Content;
using testing::ContentOf;
using testing::ExpectSame;

class LogStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        (fs::temp_directory_path() /
         absl::StrCat(
             "radish-log-store-", ::getpid(), "-",
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
            .string();
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<LogStore> OpenOrDie(LogStoreOptions o = {}) {
    o.compact_log_bytes = 0;
    auto s = LogStore::Open(dir_, o);
    EXPECT_TRUE(s.ok()) << s.status();
    return s.ok() ? *std::move(s) : nullptr;
  }

  std::string LogFile() const {
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().extension() == ".log") return e.path().string();
    }
    return "";
  }

  std::string dir_;
};

TEST_F(LogStoreTest, ReopenRecoversEverything) {
  DescriptorGenerator gen(1);
  Content want;
  {
    auto store = OpenOrDie();
    for (int b = 0; b < 5; ++b) {
      auto batch = gen.Records(b * 20, 20);
      for (const auto& r : batch) want[r.id] = r;
      ASSERT_TRUE(store->Put(batch).ok());
    }
    // An overwrite and deletes are recovered too.
    auto again = gen.Records(3, 1);
    want[again[0].id] = again[0];
    ASSERT_TRUE(store->Put(again).ok());
    ASSERT_TRUE(store->Delete({testing::IdOf(7), testing::IdOf(50)}).ok());
    want.erase(testing::IdOf(7));
    want.erase(testing::IdOf(50));
    WriteBatch meta;
    meta.meta = {{"k", "v"}};
    ASSERT_TRUE(store->Write(meta).ok());
  }
  auto store = OpenOrDie();
  ExpectSame(ContentOf(*store), want);
  EXPECT_EQ(store->Count(), want.size());
  EXPECT_EQ(store->GetMeta("k"), "v");
  EXPECT_FALSE(store->Stats().recovery.tail_dropped);
  EXPECT_EQ(store->Stats().recovery.batches_replayed, 8u);
  EXPECT_EQ(store->Get(testing::IdOf(7)).status().code(),
            absl::StatusCode::kNotFound);
}

TEST_F(LogStoreTest, TornTailAtAnyOffsetKeepsEveryCompleteBatch) {
  DescriptorGenerator gen(2);
  std::vector<Content> after;  // content after each batch
  std::vector<uint64_t> ends;  // log size after each batch
  {
    auto store = OpenOrDie();
    Content c;
    for (int b = 0; b < 6; ++b) {
      auto batch = gen.Records(b * 3, 3);
      for (const auto& r : batch) c[r.id] = r;
      ASSERT_TRUE(store->Put(batch).ok());
      after.push_back(c);
      ends.push_back(store->Stats().log_bytes);
    }
  }
  const std::string log = LogFile();
  std::string bytes;
  {
    std::ifstream in(log, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_EQ(bytes.size(), ends.back());
  std::mt19937 rng(42);
  for (int trial = 0; trial < 60; ++trial) {
    // What a crash mid-append leaves: the log cut at any byte.
    const size_t cut = rng() % bytes.size();
    {
      std::ofstream out(log, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(cut));
    }
    // The batches that end at or before the cut survive.
    int kept = -1;
    for (size_t b = 0; b < ends.size(); ++b) {
      if (ends[b] <= cut) kept = static_cast<int>(b);
    }
    auto store = OpenOrDie();
    ASSERT_NE(store, nullptr);
    ExpectSame(ContentOf(*store), kept < 0 ? Content{} : after[kept]);
    const RecoveryReport rep = store->Stats().recovery;
    const bool damaged_tail = cut != (kept < 0 ? 8 : ends[kept]);
    if (damaged_tail && cut >= 8) {
      EXPECT_TRUE(rep.tail_dropped) << "cut " << cut;
      EXPECT_EQ(rep.tail_offset, kept < 0 ? 8 : ends[kept]);
    }
    // Writes continue after the valid prefix and survive another reopen.
    auto extra = gen.Records(1000 + trial, 1);
    ASSERT_TRUE(store->Put(extra).ok());
    store.reset();
    store = OpenOrDie();
    Content want = kept < 0 ? Content{} : after[kept];
    want[extra[0].id] = extra[0];
    ExpectSame(ContentOf(*store), want);
    EXPECT_FALSE(store->Stats().recovery.tail_dropped);
    store.reset();
    std::ofstream out(log, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
}

// One flipped byte anywhere but in the last record is damage, not a torn
// tail: Open refuses with DATA_LOSS at the damaged record's offset and keeps
// the file as it is. In the last record it cannot be told from an append
// whose bytes did not all reach the disk, and only that batch is dropped.
TEST_F(LogStoreTest, FlippedByteIsRefusedUnlessInTheLastRecord) {
  DescriptorGenerator gen(2);
  std::vector<uint64_t> ends;  // log size after each batch
  Content all, but_last;
  {
    auto store = OpenOrDie();
    for (int b = 0; b < 6; ++b) {
      auto batch = gen.Records(b * 3, 3);
      but_last = all;
      for (const auto& r : batch) all[r.id] = r;
      ASSERT_TRUE(store->Put(batch).ok());
      ends.push_back(store->Stats().log_bytes);
    }
  }
  const std::string log = LogFile();
  std::string bytes;
  {
    std::ifstream in(log, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::mt19937 rng(43);
  for (int trial = 0; trial < 60; ++trial) {
    const size_t at = rng() % bytes.size();
    std::string damaged = bytes;
    damaged[at] = static_cast<char>(damaged[at] ^ (1 + rng() % 255));
    {
      std::ofstream out(log, std::ios::binary | std::ios::trunc);
      out.write(damaged.data(), static_cast<std::streamsize>(damaged.size()));
    }
    // The record holding the byte starts at `start` (0: the magic).
    size_t start = at < 8 ? 0 : 8;
    for (uint64_t end : ends) {
      if (end <= at) start = end;
    }
    auto opened = LogStore::Open(dir_, {.compact_log_bytes = 0});
    if (start == ends[ends.size() - 2]) {
      ASSERT_TRUE(opened.ok()) << "byte " << at << ": " << opened.status();
      EXPECT_TRUE((*opened)->Stats().recovery.tail_dropped);
      EXPECT_EQ((*opened)->Stats().recovery.tail_offset, start);
      ExpectSame(ContentOf(**opened), but_last);
    } else {
      ASSERT_EQ(opened.status().code(), absl::StatusCode::kDataLoss)
          << "byte " << at << ": " << opened.status();
      EXPECT_NE(opened.status().message().find(
                    absl::StrCat(log, " is damaged at byte ", start, ":")),
                absl::string_view::npos)
          << "byte " << at << ": " << opened.status();
      std::ifstream in(log, std::ios::binary);
      EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), damaged);
    }
    opened = absl::UnknownError("closed");
    std::ofstream out(log, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
}

TEST_F(LogStoreTest, SnapshotAndCompactionPreserveContent) {
  DescriptorGenerator gen(3);
  Content want;
  {
    auto store = OpenOrDie();
    for (int b = 0; b < 4; ++b) {
      auto batch = gen.Records(b * 10, 10);
      for (const auto& r : batch) want[r.id] = r;
      ASSERT_TRUE(store->Put(batch).ok());
    }
    const uint64_t before = store->Stats().log_bytes;
    ASSERT_TRUE(store->Delete({testing::IdOf(0)}).ok());
    want.erase(testing::IdOf(0));
    ASSERT_TRUE(store->Compact().ok());
    EXPECT_LT(store->Stats().log_bytes, before);
    EXPECT_EQ(store->Stats().compactions, 1u);
    // Writes after the compaction go to the new log.
    auto batch = gen.Records(100, 5);
    for (const auto& r : batch) want[r.id] = r;
    ASSERT_TRUE(store->Put(batch).ok());
    ASSERT_TRUE(store->Compact().ok());
    ExpectSame(ContentOf(*store), want);
  }
  size_t snaps = 0, logs = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    snaps += e.path().extension() == ".snap";
    logs += e.path().extension() == ".log";
  }
  EXPECT_EQ(snaps, 1u);  // older generations were deleted
  EXPECT_EQ(logs, 1u);
  auto store = OpenOrDie();
  EXPECT_TRUE(store->Stats().recovery.snapshot_loaded);
  ExpectSame(ContentOf(*store), want);
  // The identity lock survives compaction.
  auto other = gen.Records(200, 1);
  other[0].descriptor.params = "bin=20";
  EXPECT_EQ(store->Put(other).code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(LogStoreTest, BackgroundCompactionTriggersOnLogSize) {
  DescriptorGenerator gen(4);
  LogStoreOptions o;
  auto store = *LogStore::Open(dir_, {.compact_log_bytes = 64 << 10});
  Content want;
  for (int b = 0; b < 20; ++b) {
    auto batch = gen.Records(b * 10, 10);  // ~22 KB a batch
    for (const auto& r : batch) want[r.id] = r;
    ASSERT_TRUE(store->Put(batch).ok());
  }
  store->WaitForCompactionForTesting();
  EXPECT_GE(store->Stats().compactions, 1u);
  store.reset();
  ExpectSame(ContentOf(*OpenOrDie()), want);
}

TEST_F(LogStoreTest, CorruptSnapshotIsDataLoss) {
  DescriptorGenerator gen(5);
  {
    auto store = OpenOrDie();
    ASSERT_TRUE(store->Put(gen.Records(0, 10)).ok());
    ASSERT_TRUE(store->Compact().ok());
  }
  for (const auto& e : fs::directory_iterator(dir_)) {
    if (e.path().extension() != ".snap") continue;
    std::fstream f(e.path(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  auto s = LogStore::Open(dir_, {.compact_log_bytes = 0});
  EXPECT_EQ(s.status().code(), absl::StatusCode::kDataLoss) << s.status();
}

// The log store keeps no floats in memory: Get, Scan and compaction read the
// item bytes back from the files.
TEST_F(LogStoreTest, HoldsNoDescriptorFloatsInMemory) {
  DescriptorGenerator gen(11);
  auto store = OpenOrDie();
  ASSERT_TRUE(store->Put(gen.Records(0, 50)).ok());
  EXPECT_EQ(store->Stats().count, 50u);
  EXPECT_EQ(store->Stats().cached_descriptor_bytes, 0u);
  ASSERT_TRUE(store->Compact().ok());
  EXPECT_EQ(store->Stats().cached_descriptor_bytes, 0u);
  // The memory store, by contrast, holds every float.
  auto mem = NewMemoryStore();
  ASSERT_TRUE(mem->Put(gen.Records(0, 50)).ok());
  const DescriptorRecord r = gen.Record(0);
  EXPECT_EQ(
      mem->Stats().cached_descriptor_bytes,
      50 * (r.descriptor.g.size() + r.descriptor.l.size()) * sizeof(float));
}

TEST_F(LogStoreTest, GetAfterReopenReadsFromTheFile) {
  DescriptorGenerator gen(12);
  Content want;
  {
    auto store = OpenOrDie();
    auto batch = gen.Records(0, 20);
    for (const auto& r : batch) want[r.id] = r;
    ASSERT_TRUE(store->Put(batch).ok());
  }
  auto store = OpenOrDie();
  for (const auto& [id, w] : want) {
    auto got = store->Get(id);
    ASSERT_TRUE(got.ok()) << got.status();
    ExpectSame({{id, *got}}, {{id, w}});
  }
  // Damage the last item's floats on disk behind the open store: the next
  // Get of it reads the file, and its checksum catches the change.
  const std::string log = LogFile();
  const uint64_t size = fs::file_size(log);
  {
    std::fstream f(log, std::ios::in | std::ios::out | std::ios::binary);
    // The batch ends with the last item's metadata, a u32 delete count and
    // a u32 meta count; step back into the item's L floats.
    f.seekp(static_cast<std::streamoff>(size - 8 - 4 - 9 - 8));
    f.put('\x55');
    f.put('\x7f');
  }
  const std::string last = testing::IdOf(19);
  EXPECT_EQ(store->Get(last).status().code(), absl::StatusCode::kDataLoss);
  EXPECT_TRUE(store->Get(testing::IdOf(0)).ok());
}

TEST_F(LogStoreTest, GetAndScanDuringCompactionAndWrites) {
  DescriptorGenerator gen(13);
  auto store = OpenOrDie();
  // Stable ids are never written again; readers check them exactly.
  Content stable;
  {
    auto batch = gen.Records(0, 40);
    for (const auto& r : batch) stable[r.id] = r;
    ASSERT_TRUE(store->Put(batch).ok());
  }
  std::atomic<bool> stop{false};
  std::atomic<int> failures{0};
  std::atomic<uint64_t> reads{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 2; ++t) {
    readers.emplace_back([&, t] {
      std::mt19937 rng(t);
      while (!stop.load()) {
        const std::string id = testing::IdOf(rng() % 40);
        auto got = store->Get(id);
        const DescriptorRecord& w = stable.at(id);
        if (!got.ok() || got->descriptor.g != w.descriptor.g ||
            got->descriptor.l != w.descriptor.l ||
            got->metadata != w.metadata) {
          ++failures;
        }
        if (rng() % 16 == 0) {
          size_t n = 0;
          absl::Status s = store->Scan([&](const DescriptorRecord& r) {
            auto it = stable.find(r.id);
            if (it != stable.end() &&
                r.descriptor.g != it->second.descriptor.g) {
              ++failures;
            }
            ++n;
            return absl::OkStatus();
          });
          if (!s.ok() || n < 40) ++failures;
        }
        ++reads;
      }
    });
  }
  Content want = stable;
  for (int round = 0; round < 6; ++round) {
    // New ids and overwrites of the previous round's ids, then a compaction
    // that repoints and deletes the files the readers may be reading.
    auto batch = gen.Records(100 + round * 10, 10);
    if (round > 0) {
      auto again = gen.Records(100 + (round - 1) * 10, 5);
      batch.insert(batch.end(), again.begin(), again.end());
    }
    for (const auto& r : batch) want[r.id] = r;
    ASSERT_TRUE(store->Put(batch).ok());
    std::thread compactor([&] { EXPECT_TRUE(store->Compact().ok()); });
    auto during = gen.Records(1000 + round, 1);
    want[during[0].id] = during[0];
    ASSERT_TRUE(store->Put(during).ok());
    compactor.join();
  }
  while (reads.load() < 200) std::this_thread::yield();
  stop = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(store->Stats().compactions, 6u);
  ExpectSame(ContentOf(*store), want);
  store.reset();
  ExpectSame(ContentOf(*OpenOrDie()), want);
}

// A store over MemFileEnv, killed by a simulated power cut after random
// acknowledged batches: every acknowledged batch survives, whole.
TEST(LogStoreCrash, AcknowledgedBatchesSurviveRandomCrashes) {
  DescriptorGenerator gen(6);
  MemFileEnv env;
  const std::string dir = "/db";
  Content acked;
  std::mt19937 rng(7);
  size_t next_id = 0;
  for (int round = 0; round < 40; ++round) {
    auto opened = LogStore::Open(dir, {.env = &env, .compact_log_bytes = 0});
    ASSERT_TRUE(opened.ok()) << round << ": " << opened.status();
    auto store = *std::move(opened);
    ExpectSame(ContentOf(*store), acked);
    const int batches = 1 + rng() % 4;
    for (int b = 0; b < batches; ++b) {
      auto batch = gen.Records(next_id, 1 + rng() % 3);
      next_id += batch.size();
      if (rng() % 5 == 0 && !acked.empty()) {
        WriteBatch wb;
        wb.deletes = {acked.begin()->first};
        ASSERT_TRUE(store->Write(wb).ok());
        acked.erase(acked.begin());
      }
      ASSERT_TRUE(store->Put(batch).ok());
      for (const auto& r : batch) acked[r.id] = r;
      if (rng() % 7 == 0) {
        ASSERT_TRUE(store->Compact().ok());
      }
    }
    // A write that is in flight when the power goes: it fails part-way (or
    // lands without its fsync) and must not be acknowledged.
    env.FailAppendsAfterForTesting(1 + rng() % 3000);
    EXPECT_FALSE(store->Put(gen.Records(next_id, 2)).ok());
    next_id += 2;
    store.reset();
    env.CrashForTesting(rng(), /*garbage_in_torn_part=*/round % 2 == 0);
  }
}

TEST(StoreContract, BadBatchesChangeNothing) {
  MemFileEnv env;
  std::vector<std::unique_ptr<DescriptorStore>> stores;
  stores.push_back(NewMemoryStore());
  stores.push_back(
      *LogStore::Open("/db", {.env = &env, .compact_log_bytes = 0}));
  for (auto& store : stores) {
    DescriptorGenerator gen(8);
    ASSERT_TRUE(store->Put(gen.Records(0, 3)).ok());
    const Content before = ContentOf(*store);
    auto dup = gen.Records(10, 2);
    dup[1].id = dup[0].id;
    EXPECT_EQ(store->Put(dup).code(), absl::StatusCode::kInvalidArgument);
    auto empty = gen.Records(20, 2);
    empty[1].id = "";
    EXPECT_EQ(store->Put(empty).code(), absl::StatusCode::kInvalidArgument);
    auto nan = gen.Records(30, 2);
    nan[1].descriptor.l[5] = std::nanf("");
    EXPECT_EQ(store->Put(nan).code(), absl::StatusCode::kInvalidArgument);
    auto short_g = gen.Records(40, 1);
    short_g[0].descriptor.g.pop_back();
    EXPECT_EQ(store->Put(short_g).code(), absl::StatusCode::kInvalidArgument);
    auto other = gen.Records(50, 1);
    other[0].descriptor.version = "radish-rd/2";
    absl::Status s = store->Put(other);
    EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_NE(s.message().find("radish-rd/2"), absl::string_view::npos) << s;
    EXPECT_NE(s.message().find("radish-rd/1"), absl::string_view::npos) << s;
    EXPECT_EQ(store->Delete({"nope"}).code(), absl::StatusCode::kNotFound);
    EXPECT_EQ(store->Delete({testing::IdOf(0), testing::IdOf(0)}).code(),
              absl::StatusCode::kInvalidArgument);
    ExpectSame(ContentOf(*store), before);
    EXPECT_EQ(store->Stats().count, 3u);
  }
}

}  // namespace
}  // namespace radish::index
