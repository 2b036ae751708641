// The radish-index binary itself: flags, health, SIGTERM, and durability
// under SIGKILL at random moments of an insert stream.
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "radish/v1/index.grpc.pb.h"
#include "tests/services/index/index_test_util.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

// The item a crash round sends as its i-th: a function of (round, i), so the
// test regenerates it to check a recovered copy bit for bit.
v1::InsertRequest CrashItem(int round, int i) {
  std::mt19937 rng(static_cast<uint32_t>(round * 1'000'003 + i));
  v1::InsertRequest r = testing::InsertOf(absl::StrCat("r", round, "_", i),
                                          testing::RandomDescriptor(rng));
  (*r.mutable_metadata())["round"] = std::to_string(round);
  return r;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A radish-index child process on a free port, serving once Start returns
// true.
class IndexProcess {
 public:
  IndexProcess(const std::string& data, const std::string& log,
               const std::vector<std::string>& extra = {})
      : addr_(absl::StrCat("127.0.0.1:", testing::FreeLoopbackPort())),
        process_(Argv(addr_, data, extra), log) {
    // Short reconnect backoff: the first health checks race the start-up,
    // and gRPC's default would wait a second after each refused connect.
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 50);
    args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 50);
    args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 100);
    channel_ = grpc::CreateCustomChannel(
        addr_, grpc::InsecureChannelCredentials(), args);
    stub_ = v1::Index::NewStub(channel_);
  }

  bool WaitHealthy() {
    for (int i = 0; i < 150; ++i) {
      absl::StatusOr<int> s =
          testing::HealthCheck(channel_, std::chrono::milliseconds(200));
      if (s.ok() && *s == 1) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  v1::Index::Stub* stub() { return stub_.get(); }
  testing::Subprocess& process() { return process_; }

 private:
  static std::vector<std::string> Argv(const std::string& addr,
                                       const std::string& data,
                                       const std::vector<std::string>& extra) {
    std::vector<std::string> argv = {RADISH_INDEX_BIN, "--listen=" + addr,
                                     "--data=" + data, "--workers=1"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  }

  std::string addr_;
  testing::Subprocess process_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Index::Stub> stub_;
};

// Expects item (round, i) to be stored exactly as sent.
void ExpectStored(v1::Index::Stub* stub, int round, int i) {
  const v1::InsertRequest want = CrashItem(round, i);
  grpc::ClientContext ctx;
  v1::GetRequest get;
  get.set_id(want.id());
  v1::GetResponse got;
  grpc::Status s = stub->Get(&ctx, get, &got);
  ASSERT_TRUE(s.ok()) << "acknowledged " << want.id()
                      << " is missing: " << s.error_message();
  EXPECT_TRUE(testing::SameBits(got.record().global(), want.record().global()))
      << want.id();
  EXPECT_TRUE(testing::SameBits(got.record().local(), want.record().local()))
      << want.id();
  EXPECT_EQ(got.metadata().at("round"), std::to_string(round));
}

uint64_t Count(v1::Index::Stub* stub) {
  grpc::ClientContext ctx;
  v1::StatsResponse stats;
  EXPECT_TRUE(stub->Stats(&ctx, {}, &stats).ok());
  return stats.count();
}

TEST(IndexBinary, HelpDescribesTheFlags) {
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_INDEX_BIN, "--help"}, &out), 0) << out;
  for (const char* flag : {"--listen", "--data", "--prefilter", "--max_k"}) {
    EXPECT_THAT(out, HasSubstr(flag));
  }
  EXPECT_THAT(out, HasSubstr("Example"));
}

TEST(IndexBinary, RejectsABadPrefilterString) {
  const std::string data =
      ::testing::TempDir() + "/index_bad_flag_" + std::to_string(getpid());
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_INDEX_BIN, "--data=" + data,
                                 "--prefilter=annoy:trees=3"},
                                &out),
            2)
      << out;
  EXPECT_THAT(out, HasSubstr("annoy"));
  std::filesystem::remove_all(data);
}

v1::StatsResponse StatsOf(v1::Index::Stub* stub) {
  grpc::ClientContext ctx;
  v1::StatsResponse stats;
  EXPECT_TRUE(stub->Stats(&ctx, {}, &stats).ok());
  return stats;
}

// --profile creates the index with a profile, which Stats reports, which
// decides what it takes, and which it keeps: started again without the flag
// it still has it, and with another one it exits 2 naming both.
TEST(IndexBinary, AProfileGivenAtCreationIsKeptForLife) {
  const std::string data =
      ::testing::TempDir() + "/index_profile_" + std::to_string(getpid());
  const std::string log = data + ".log";
  std::filesystem::remove_all(data);
  {
    IndexProcess server(data, log, {"--profile=paper"});
    ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log);
    const v1::StatsResponse stats = StatsOf(server.stub());
    ASSERT_TRUE(stats.has_profile());
    EXPECT_EQ(stats.count(), 0u);
    EXPECT_EQ(stats.profile().name(), "paper");
    EXPECT_EQ(stats.profile().descriptor_kind(), "hybrid");
    EXPECT_EQ(stats.profile().params_key(),
              "bin=30,grid=3,offset=0,width=256,align=none,views=13");
    EXPECT_EQ(stats.profile().params().views(), 13u);
    EXPECT_EQ(stats.profile().weight_local(), 0.5);
    EXPECT_EQ(stats.profile().context_k(), 0u);
    std::mt19937 rng(7);
    std::vector<v1::InsertResponse> responses;
    ASSERT_TRUE(
        testing::InsertStream(
            server.stub(),
            {testing::InsertOf("other", testing::OtherParamsDescriptor(rng)),
             CrashItem(0, 0)},
            &responses)
            .ok());
    ASSERT_EQ(responses.size(), 2u);
    for (const v1::InsertResponse& r : responses) {
      if (r.id() == "other") {
        EXPECT_EQ(r.error().code(), grpc::StatusCode::FAILED_PRECONDITION);
        EXPECT_THAT(r.error().message(), HasSubstr("profile is paper"));
      } else {
        EXPECT_FALSE(r.has_error()) << r.error().message();
      }
    }
    server.process().Signal(SIGTERM);
    EXPECT_EQ(server.process().Wait(std::chrono::seconds(15)), 0);
  }
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_INDEX_BIN, "--data=" + data,
                                 "--profile=radish", "--metrics_listen=",
                                 absl::StrCat("--listen=127.0.0.1:",
                                              testing::FreeLoopbackPort())},
                                &out),
            2)
      << out;
  EXPECT_THAT(out, HasSubstr("profile is paper"));
  EXPECT_THAT(out, HasSubstr("not radish"));
  IndexProcess again(data, log);
  ASSERT_TRUE(again.WaitHealthy()) << ReadAll(log);
  const v1::StatsResponse stats = StatsOf(again.stub());
  EXPECT_EQ(stats.profile().name(), "paper");
  EXPECT_EQ(stats.count(), 1u);
  again.process().Signal(SIGTERM);
  EXPECT_EQ(again.process().Wait(std::chrono::seconds(15)), 0);
  std::filesystem::remove_all(data);
}

TEST(IndexBinary, ServesThenStopsCleanlyOnSigtermAndKeepsTheData) {
  const std::string data =
      ::testing::TempDir() + "/index_sigterm_" + std::to_string(getpid());
  const std::string log = ::testing::TempDir() + "/index_sigterm_" +
                          std::to_string(getpid()) + ".log";
  std::filesystem::remove_all(data);
  {
    IndexProcess server(data, log);
    ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log);
    std::vector<v1::InsertRequest> requests;
    for (int i = 0; i < 20; ++i) requests.push_back(CrashItem(0, i));
    std::vector<v1::InsertResponse> responses;
    ASSERT_TRUE(
        testing::InsertStream(server.stub(), requests, &responses).ok());
    ASSERT_EQ(responses.size(), 20u);
    server.process().Signal(SIGTERM);
    EXPECT_EQ(server.process().Wait(std::chrono::seconds(15)), 0)
        << ReadAll(log);
  }
  IndexProcess again(data, log);
  ASSERT_TRUE(again.WaitHealthy()) << ReadAll(log);
  EXPECT_EQ(Count(again.stub()), 20u);
  for (int i = 0; i < 20; ++i) ExpectStored(again.stub(), 0, i);
  // The tags came back in the same pass over the store as the rows.
  for (const char* round : {"0", "1"}) {
    v1::SearchRequest search;
    search.set_id("r0_3");
    search.set_k(30);
    v1::Filter* f = search.add_filters();
    f->set_key("round");
    f->add_values(round);
    std::vector<v1::SearchResponse> chunks;
    ASSERT_TRUE(testing::SearchStream(again.stub(), search, &chunks).ok());
    size_t found = 0;
    for (const v1::SearchResponse& c : chunks) found += c.results_size();
    EXPECT_EQ(found, round == std::string("0") ? 20u : 0u) << round;
  }
  again.process().Signal(SIGTERM);
  EXPECT_EQ(again.process().Wait(std::chrono::seconds(15)), 0);
  std::filesystem::remove_all(data);
}

// A bulk load (Import) SIGKILLed after its first durable batch: the restarted
// server keeps that batch, finishes the load (normalisers over it, the mark
// cleared, said in Stats.recovery) and serves searches at once.
TEST(IndexBinary, AnImportKilledMidwayKeepsItsDurableBatchesAndServes) {
  const std::string data =
      ::testing::TempDir() + "/index_import_kill_" + std::to_string(getpid());
  const std::string log = data + ".log";
  std::filesystem::remove_all(data);
  constexpr int kBatch = 4096;  // IndexServiceOptions::import_batch
  {
    IndexProcess server(data, log);
    ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log);
    grpc::ClientContext ctx;
    v1::ImportResponse response;
    auto writer = server.stub()->Import(&ctx, &response);
    // 512 items a message (some 2.5 MB: the server takes 4 MB at most).
    for (int m = 0; m < 12; ++m) {
      v1::ImportRequest request;
      for (int i = m * 512; i < (m + 1) * 512; ++i) {
        *request.add_items() = CrashItem(7, i);
      }
      ASSERT_TRUE(writer->Write(request));
    }
    // The first batch is durable once Stats counts it; the rest is not.
    bool stored = false;
    for (int i = 0; i < 500 && !stored; ++i) {
      grpc::ClientContext c;
      v1::StatsResponse stats;
      stored = server.stub()->Stats(&c, {}, &stats).ok() &&
               stats.bulk_loaded() == kBatch && stats.bulk_loading();
      if (!stored) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(stored) << ReadAll(log);
    server.process().Signal(SIGKILL);
    server.process().Wait(std::chrono::seconds(15));
  }
  IndexProcess again(data, log);
  ASSERT_TRUE(again.WaitHealthy()) << ReadAll(log);
  grpc::ClientContext c;
  v1::StatsResponse stats;
  ASSERT_TRUE(again.stub()->Stats(&c, {}, &stats).ok());
  EXPECT_EQ(stats.count(), static_cast<uint64_t>(kBatch));
  EXPECT_FALSE(stats.bulk_loading());
  EXPECT_THAT(stats.recovery(), HasSubstr("interrupted bulk load"));
  EXPECT_GT(stats.max_global(), 0);
  for (int i : {0, 1234, kBatch - 1}) ExpectStored(again.stub(), 7, i);
  v1::SearchRequest search;
  search.set_id("r7_5");
  search.set_k(3);
  std::vector<v1::SearchResponse> chunks;
  grpc::Status s = testing::SearchStream(again.stub(), search, &chunks);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_FALSE(chunks.empty());
  EXPECT_EQ(chunks[0].results(0).id(), "r7_5");
  again.process().Signal(SIGTERM);
  EXPECT_EQ(again.process().Wait(std::chrono::seconds(15)), 0);
  std::filesystem::remove_all(data);
}

// Streams inserts, SIGKILLs the server at a random moment, restarts it and
// checks that every acknowledged item is there, bit for bit; many rounds
// over one data directory. Ends with a torn tail appended by hand.
TEST(IndexBinary, AcknowledgedItemsSurviveSigkillAtRandomMoments) {
  const std::string data =
      ::testing::TempDir() + "/index_sigkill_" + std::to_string(getpid());
  const std::string log = ::testing::TempDir() + "/index_sigkill_" +
                          std::to_string(getpid()) + ".log";
  std::filesystem::remove_all(data);
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE(absl::StrCat("seed ", seed));
  std::mt19937 rng(seed);
  constexpr int kMaxRounds = 15;
  constexpr int kMaxItemsPerRound = 4000;
  const auto budget_end = Clock::now() + std::chrono::seconds(40);

  std::vector<std::vector<int>> acked(kMaxRounds);
  uint64_t total_acked = 0, total_sent = 0;
  int round = 0;
  for (; round < kMaxRounds && Clock::now() < budget_end; ++round) {
    IndexProcess server(data, log);
    ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log);
    // The previous round's acknowledgements are the ones a kill threatens.
    if (round > 0) {
      for (int i : acked[round - 1]) ExpectStored(server.stub(), round - 1, i);
      const uint64_t count = Count(server.stub());
      EXPECT_GE(count, total_acked);
      EXPECT_LE(count, total_sent);
    }
    if (::testing::Test::HasFailure()) break;

    grpc::ClientContext ctx;
    auto stream = server.stub()->Insert(&ctx);
    std::mutex mu;
    int sent = 0;
    std::thread writer([&] {
      for (int i = 0; i < kMaxItemsPerRound; ++i) {
        {
          std::lock_guard<std::mutex> l(mu);
          ++sent;  // counted before the write: it may be stored unacked
        }
        if (!stream->Write(CrashItem(round, i))) break;
      }
      stream->WritesDone();
    });
    std::thread reader([&] {
      v1::InsertResponse r;
      while (stream->Read(&r)) {
        if (r.has_error()) {
          ADD_FAILURE() << r.id() << ": " << r.error().message();
          continue;
        }
        const int i = std::stoi(r.id().substr(r.id().find('_') + 1));
        std::lock_guard<std::mutex> l(mu);
        acked[round].push_back(i);
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(
        std::uniform_int_distribution<int>(5, 400)(rng)));
    server.process().Signal(SIGKILL);
    EXPECT_EQ(server.process().Wait(std::chrono::seconds(10)), 128 + SIGKILL);
    writer.join();
    reader.join();
    stream->Finish().IgnoreError();
    total_acked += acked[round].size();
    total_sent += sent;
    std::printf("round %d: sent %d, acknowledged %zu before SIGKILL\n", round,
                sent, acked[round].size());
  }
  EXPECT_GE(round, 10) << "fewer rounds than planned fit in the budget";
  EXPECT_GT(total_acked, 0u);

  // A torn write: half a record header at the end of the newest log.
  std::filesystem::path newest;
  for (const auto& e : std::filesystem::directory_iterator(data)) {
    if (e.path().extension() == ".log" &&
        (newest.empty() || e.path().filename() > newest.filename())) {
      newest = e.path();
    }
  }
  ASSERT_FALSE(newest.empty());
  {
    std::ofstream out(newest, std::ios::app | std::ios::binary);
    out.write("\x40\x00\x00\x00\x12", 5);
  }
  IndexProcess final_server(data, log);
  ASSERT_TRUE(final_server.WaitHealthy()) << ReadAll(log);
  for (int r = 0; r < round; ++r) {
    for (int i : acked[r]) ExpectStored(final_server.stub(), r, i);
  }
  EXPECT_GE(Count(final_server.stub()), total_acked);
  final_server.process().Signal(SIGTERM);
  EXPECT_EQ(final_server.process().Wait(std::chrono::seconds(15)), 0);
  EXPECT_THAT(ReadAll(log), HasSubstr("torn tail"));
  std::filesystem::remove_all(data);
}

}  // namespace
}  // namespace radish
