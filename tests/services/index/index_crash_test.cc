// SIGKILL during a stream of 10,000 inserts into the real radish-index, 20
// times: right after start, mid-stream, right after an acknowledgement (the
// next group is then in its write and fdatasync) and during a compaction
// (--compact_log_bytes makes them frequent). After each kill the data
// directory must pass `radish-index --verify`, and after each restart every
// acknowledged item must be there bit for bit.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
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

constexpr int kItems = 10'000;
constexpr int kKills = 20;

// Item i of the stream, regenerated to check a recovered copy bit for bit.
v1::InsertRequest StreamItem(int i) {
  std::mt19937 rng(static_cast<uint32_t>(i) * 2'654'435'761u + 17);
  v1::InsertRequest r =
      testing::InsertOf(absl::StrCat("c", i), testing::RandomDescriptor(rng),
                        /*upsert=*/true);
  (*r.mutable_metadata())["i"] = std::to_string(i);
  return r;
}

enum class KillAt { kStart, kMidStream, kAfterAck, kCompaction };
const char* Name(KillAt k) {
  switch (k) {
    case KillAt::kStart:
      return "start";
    case KillAt::kMidStream:
      return "mid-stream";
    case KillAt::kAfterAck:
      return "after-ack";
    case KillAt::kCompaction:
      return "compaction";
  }
  return "?";
}

// Items [0, n) are stored exactly as sent; checked by 4 threads.
void ExpectStoredPrefix(v1::Index::Stub* stub, int n) {
  std::atomic<int> next{0}, missing{0}, differ{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = next++; i < n; i = next++) {
        const v1::InsertRequest want = StreamItem(i);
        grpc::ClientContext ctx;
        v1::GetRequest get;
        get.set_id(want.id());
        v1::GetResponse got;
        if (!stub->Get(&ctx, get, &got).ok()) {
          ++missing;
        } else if (!testing::SameBits(got.record().global(),
                                      want.record().global()) ||
                   !testing::SameBits(got.record().local(),
                                      want.record().local()) ||
                   got.metadata().at("i") != want.metadata().at("i")) {
          ++differ;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(missing.load(), 0) << "acknowledged items missing of " << n;
  EXPECT_EQ(differ.load(), 0) << "acknowledged items changed of " << n;
}

uint64_t Count(v1::Index::Stub* stub) {
  grpc::ClientContext ctx;
  v1::StatsResponse stats;
  EXPECT_TRUE(stub->Stats(&ctx, {}, &stats).ok());
  return stats.count();
}

// Runs `radish-index --verify`; returns its output, expects exit 0.
std::string VerifyOffline(const std::string& data) {
  std::string out;
  EXPECT_EQ(testing::RunCommand(
                {RADISH_INDEX_BIN, "--verify", "--data=" + data}, &out),
            0)
      << out;
  return out;
}

// The stored-items count in a --verify summary ("N items stored").
uint64_t VerifiedItems(const std::string& summary) {
  const size_t at = summary.find(" items stored");
  if (at == std::string::npos) return 0;
  const size_t start = summary.rfind('\n', at) + 1;
  return std::stoull(summary.substr(start, at - start));
}

// The generations in a data directory (log_store.h names the files).
struct Generations {
  uint64_t newest_log = 0, newest_snap = 0, oldest = ~uint64_t{0};
  bool tmp = false;  // a snapshot being written
};
Generations GenerationsIn(const std::string& data) {
  Generations g;
  for (const auto& e : fs::directory_iterator(data)) {
    const std::string name = e.path().filename().string();
    if (absl::EndsWith(name, ".tmp")) {
      g.tmp = true;
      continue;
    }
    const size_t dash = name.find('-'), dot = name.find('.');
    if (dash == std::string::npos || dot == std::string::npos) continue;
    const uint64_t gen = std::stoull(name.substr(dash + 1, dot - dash - 1));
    g.oldest = std::min(g.oldest, gen);
    if (absl::EndsWith(name, ".log"))
      g.newest_log = std::max(g.newest_log, gen);
    if (absl::EndsWith(name, ".snap")) {
      g.newest_snap = std::max(g.newest_snap, gen);
    }
  }
  return g;
}

// Whether a compaction that began after `before` is unfinished in `now`: a
// snapshot being written, a new log without its snapshot, or older
// generations not yet deleted.
bool CompactionCaught(const Generations& before, const Generations& now) {
  const bool new_log = now.newest_log > before.newest_log;
  return now.tmp || (new_log && now.newest_snap < now.newest_log) ||
         (now.newest_snap > 0 && now.oldest < now.newest_snap);
}

TEST(IndexCrash, SigkillAtRandomMomentsOfTenThousandInserts) {
  const std::string data =
      ::testing::TempDir() + "/index_crash_" + std::to_string(getpid());
  const std::string log = ::testing::TempDir() + "/index_crash_" +
                          std::to_string(getpid()) + ".log";
  fs::remove_all(data);
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE(absl::StrCat("seed ", seed));
  std::mt19937 rng(seed);
  std::vector<KillAt> plan;
  for (int i = 0; i < kKills; ++i) {
    plan.push_back(i < 3    ? KillAt::kStart
                   : i < 8  ? KillAt::kMidStream
                   : i < 14 ? KillAt::kAfterAck
                            : KillAt::kCompaction);
  }
  std::shuffle(plan.begin(), plan.end(), rng);
  const std::vector<std::string> flags = {"--workers=1",
                                          "--compact_log_bytes=262144"};

  int acked = 0;     // items [0, acked) are acknowledged
  int max_sent = 0;  // no item at or above this was ever sent
  int during_compaction = 0;
  for (int round = 0; round <= kKills; ++round) {
    const bool last = round == kKills;
    IndexProcess server(RADISH_INDEX_BIN, data, log, flags);
    ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log);
    ExpectStoredPrefix(server.stub(), acked);
    const uint64_t count = Count(server.stub());
    EXPECT_GE(count, static_cast<uint64_t>(acked));
    EXPECT_LE(count, static_cast<uint64_t>(max_sent));
    if (::testing::Test::HasFailure()) break;

    // Resend from the first unacknowledged item (upserts: a sent but
    // unacknowledged item may be stored already).
    const int first = acked;
    const Generations at_start = GenerationsIn(data);
    const KillAt kill = last ? KillAt::kStart : plan[round];
    const int left_rounds = kKills - round;
    const int target =
        first + 1 +
        static_cast<int>(rng() % std::max(1, 2 * (kItems - first) /
                                                 std::max(1, left_rounds)));
    grpc::ClientContext ctx;
    auto stream = server.stub()->Insert(&ctx);
    std::mutex mu;
    std::condition_variable cv;
    int round_acked = 0;
    std::atomic<int> sent{first};
    std::thread writer([&] {
      for (int i = first; i < kItems; ++i) {
        sent = i + 1;  // before the write: it may be stored unacknowledged
        if (!stream->Write(StreamItem(i))) break;
      }
      stream->WritesDone();
    });
    std::thread reader([&] {
      v1::InsertResponse r;
      while (stream->Read(&r)) {
        std::lock_guard<std::mutex> l(mu);
        if (r.has_error()) {
          ADD_FAILURE() << r.id() << ": " << r.error().message();
        } else {
          // Acknowledgements come in request order.
          EXPECT_EQ(r.id(), absl::StrCat("c", first + round_acked));
          ++round_acked;
        }
        cv.notify_all();
      }
      std::lock_guard<std::mutex> l(mu);
      cv.notify_all();
    });
    auto acked_at_least = [&](int n, std::chrono::seconds limit) {
      std::unique_lock<std::mutex> l(mu);
      return cv.wait_for(l, limit, [&] { return first + round_acked >= n; });
    };
    if (last) {
      EXPECT_TRUE(acked_at_least(kItems, std::chrono::seconds(60)));
    } else if (kill == KillAt::kStart) {
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % 5000));
    } else if (kill == KillAt::kMidStream) {
      acked_at_least(target, std::chrono::seconds(20));
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % 3000));
    } else if (kill == KillAt::kAfterAck) {
      acked_at_least(target, std::chrono::seconds(20));
    } else {
      // Wait for the next compaction to begin, then kill within ~1 ms.
      const auto until =
          std::chrono::steady_clock::now() + std::chrono::seconds(20);
      while (!CompactionCaught(at_start, GenerationsIn(data)) &&
             std::chrono::steady_clock::now() < until && sent < kItems) {
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % 1000));
    }
    if (last) {
      server.process().Signal(SIGTERM);
      EXPECT_EQ(server.process().Wait(std::chrono::seconds(30)), 0)
          << ReadAll(log);
    } else {
      server.process().Signal(SIGKILL);
      EXPECT_EQ(server.process().Wait(std::chrono::seconds(10)), 128 + SIGKILL);
    }
    writer.join();
    reader.join();
    stream->Finish().IgnoreError();
    acked = first + round_acked;
    max_sent = std::max(max_sent, sent.load());
    const bool mid_compaction =
        !last && CompactionCaught(at_start, GenerationsIn(data));
    during_compaction += mid_compaction;

    // The crashed directory verifies offline, before any recovery ran.
    const std::string summary = VerifyOffline(data);
    EXPECT_GE(VerifiedItems(summary), static_cast<uint64_t>(acked)) << summary;
    EXPECT_LE(VerifiedItems(summary), static_cast<uint64_t>(max_sent))
        << summary;
    std::printf("kill %2d (%s): acknowledged %d..%d, sent to %d%s%s\n", round,
                last ? "none, SIGTERM" : Name(kill), first, acked, sent.load(),
                mid_compaction ? ", during a compaction" : "",
                absl::StrContains(summary, "torn tail") ? ", torn tail" : "");
  }
  EXPECT_EQ(acked, kItems);
  // Proof that the kill points were reached, not just planned.
  EXPECT_GE(during_compaction, 1) << "no kill landed during a compaction";

  // A clean shutdown leaves nothing for recovery to drop.
  const std::string summary = VerifyOffline(data);
  EXPECT_THAT(summary, ::testing::Not(HasSubstr("torn tail"))) << summary;
  EXPECT_EQ(VerifiedItems(summary), static_cast<uint64_t>(kItems)) << summary;
  IndexProcess final_server(RADISH_INDEX_BIN, data, log, flags);
  ASSERT_TRUE(final_server.WaitHealthy()) << ReadAll(log);
  EXPECT_EQ(Count(final_server.stub()), static_cast<uint64_t>(kItems));
  ExpectStoredPrefix(final_server.stub(), kItems);
  final_server.process().Signal(SIGTERM);
  EXPECT_EQ(final_server.process().Wait(std::chrono::seconds(30)), 0);
  fs::remove_all(data);
}

TEST(IndexCrash, VerifyFailsADamagedDirectoryAndMissingOne) {
  const std::string data =
      ::testing::TempDir() + "/index_crash_verify_" + std::to_string(getpid());
  fs::remove_all(data);
  std::string out;
  EXPECT_EQ(testing::RunCommand(
                {RADISH_INDEX_BIN, "--verify", "--data=" + data}, &out),
            1)
      << out;
  EXPECT_FALSE(fs::exists(data)) << "--verify must not create the directory";
  fs::create_directories(data);
  {
    // A snapshot that is garbage: damage no crash can leave.
    std::ofstream(data + "/snap-00000000000000000002.snap") << "not a snapshot";
  }
  EXPECT_EQ(testing::RunCommand(
                {RADISH_INDEX_BIN, "--verify", "--data=" + data}, &out),
            1)
      << out;
  EXPECT_THAT(out, HasSubstr("PROBLEM"));
  EXPECT_THAT(out, HasSubstr("FAILED"));
  fs::remove_all(data);
}

}  // namespace
}  // namespace radish
