// The radish-index binary's observability: request counters move by exactly
// the calls made, also under concurrent callers; the index gauges match what
// is stored; request ids are echoed; --log_level is checked.
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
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
#include "tests/testing/http_get.h"
#include "tests/testing/prometheus_text.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using ::testing::Optional;
using Samples = std::vector<testing::PrometheusSample>;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::optional<double> Requests(const Samples& s, const std::string& method,
                               const std::string& code) {
  return testing::FindSample(
      s, "radish_grpc_requests_total",
      {{"method", "/radish.v1.Index/" + method}, {"code", code}});
}

std::optional<double> Durations(const Samples& s, const std::string& method) {
  return testing::FindSample(s, "radish_grpc_request_duration_seconds_count",
                             {{"method", "/radish.v1.Index/" + method}});
}

Samples Scrape(int port) {
  absl::StatusOr<std::string> text = testing::HttpGet(port, "/metrics");
  EXPECT_TRUE(text.ok()) << text.status();
  if (!text.ok()) return {};
  absl::StatusOr<Samples> samples = testing::ParsePrometheusText(*text);
  EXPECT_TRUE(samples.ok()) << samples.status();
  return samples.ok() ? *samples : Samples{};
}

TEST(IndexObservability, MetricsCountEveryCallAndMirrorTheIndex) {
  // The pid keeps concurrent runs (other checkouts) apart.
  const std::string data =
      absl::StrCat(::testing::TempDir(), "/index_metrics_", getpid());
  const std::string log = data + ".log";
  std::filesystem::remove_all(data);
  const std::string addr =
      absl::StrCat("127.0.0.1:", testing::FreeLoopbackPort());
  const int metrics_port = testing::FreeLoopbackPort();
  testing::Subprocess server(
      {RADISH_INDEX_BIN, "--listen=" + addr, "--data=" + data, "--workers=2",
       absl::StrCat("--metrics_listen=127.0.0.1:", metrics_port),
       "--log_level=debug"},
      log);
  auto channel = grpc::CreateChannel(addr, grpc::InsecureChannelCredentials());
  bool healthy = false;
  for (int i = 0; i < 150 && !healthy; ++i) {
    absl::StatusOr<int> s =
        testing::HealthCheck(channel, std::chrono::milliseconds(200));
    healthy = s.ok() && *s == 1;
    if (!healthy) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(healthy) << ReadAll(log);
  auto stub = v1::Index::NewStub(channel);

  const Samples empty = Scrape(metrics_port);
  EXPECT_THAT(testing::FindSample(empty, "radish_index_descriptors"),
              Optional(0.0));
  EXPECT_THAT(testing::FindSample(empty, "radish_index_wal_last_sequence"),
              Optional(0.0));

  // One Insert stream of 25 items: one call, OK.
  std::mt19937 rng(7);
  std::vector<v1::InsertRequest> items;
  for (int i = 0; i < 25; ++i) {
    items.push_back(testing::InsertOf(absl::StrCat("m", i),
                                      testing::RandomDescriptor(rng)));
  }
  std::vector<v1::InsertResponse> acks;
  ASSERT_TRUE(testing::InsertStream(stub.get(), items, &acks).ok());
  ASSERT_EQ(acks.size(), 25u);

  // Concurrent callers: 4 threads x 10 Stats (OK) and x 5 Gets of unknown
  // ids (NOT_FOUND), interleaved.
  constexpr int kThreads = 4, kStats = 10, kGets = 5;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&stub, t] {
      for (int i = 0; i < kStats; ++i) {
        grpc::ClientContext ctx;
        v1::StatsResponse r;
        EXPECT_TRUE(stub->Stats(&ctx, {}, &r).ok());
        if (i >= kGets) continue;
        grpc::ClientContext get_ctx;
        v1::GetRequest get;
        get.set_id(absl::StrCat("missing-", t, "-", i));
        v1::GetResponse got;
        EXPECT_EQ(stub->Get(&get_ctx, get, &got).error_code(),
                  grpc::StatusCode::NOT_FOUND);
      }
    });
  }
  for (std::thread& t : threads) t.join();

  // A Delete naming no ids is INVALID_ARGUMENT; its id comes back.
  {
    grpc::ClientContext ctx;
    ctx.AddMetadata("x-request-id", "index-req-42");
    v1::DeleteResponse r;
    EXPECT_EQ(stub->Delete(&ctx, {}, &r).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
    auto it = ctx.GetServerTrailingMetadata().find("x-request-id");
    ASSERT_NE(it, ctx.GetServerTrailingMetadata().end());
    EXPECT_EQ(std::string(it->second.data(), it->second.size()),
              "index-req-42");
  }
  v1::StatsResponse stats;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub->Stats(&ctx, {}, &stats).ok());
  }

  const Samples s = Scrape(metrics_port);
  EXPECT_THAT(Requests(s, "Insert", "OK"), Optional(1.0));
  EXPECT_THAT(Requests(s, "Stats", "OK"), Optional(kThreads * kStats + 1.0));
  EXPECT_THAT(Requests(s, "Get", "NOT_FOUND"),
              Optional(kThreads * kGets * 1.0));
  EXPECT_EQ(Requests(s, "Get", "OK"), std::nullopt);
  EXPECT_THAT(Requests(s, "Delete", "INVALID_ARGUMENT"), Optional(1.0));
  EXPECT_THAT(Durations(s, "Insert"), Optional(1.0));
  EXPECT_THAT(Durations(s, "Stats"), Optional(kThreads * kStats + 1.0));
  EXPECT_THAT(Durations(s, "Get"), Optional(kThreads * kGets * 1.0));
  EXPECT_THAT(Durations(s, "Delete"), Optional(1.0));
  EXPECT_THAT(testing::FindSample(s, "radish_grpc_requests_in_flight"),
              Optional(0.0));

  // The index gauges are what Stats reports and what was stored.
  EXPECT_EQ(stats.count(), 25u);
  EXPECT_THAT(testing::FindSample(s, "radish_index_descriptors"),
              Optional(25.0));
  EXPECT_THAT(testing::FindSample(s, "radish_index_prefilter_pending_items"),
              Optional(25.0));  // below the pre-filter's minimum size
  std::optional<double> seq =
      testing::FindSample(s, "radish_index_wal_last_sequence");
  ASSERT_TRUE(seq.has_value());
  EXPECT_GE(*seq, 1.0);  // group commit: one or more batches
  EXPECT_LE(*seq, 25.0);
  std::optional<double> wal = testing::FindSample(s, "radish_index_wal_bytes");
  ASSERT_TRUE(wal.has_value());
  EXPECT_GT(*wal, 25 * 540 * 4.0);  // at least the floats themselves
  std::optional<double> m_g = testing::FindSample(s, "radish_index_normaliser",
                                                  {{"component", "global"}});
  std::optional<double> m_l = testing::FindSample(s, "radish_index_normaliser",
                                                  {{"component", "local"}});
  ASSERT_TRUE(m_g.has_value() && m_l.has_value());
  EXPECT_GT(*m_g, 0.0);
  EXPECT_GT(*m_l, 0.0);
  EXPECT_THAT(testing::FindSample(s, "radish_index_compactions_total"),
              Optional(0.0));
  EXPECT_THAT(testing::FindSample(s, "radish_index_recovery_batches_replayed"),
              Optional(0.0));

  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(std::chrono::seconds(15)), 0);
  const std::string text = ReadAll(log);
  EXPECT_THAT(text, HasSubstr("rpc start request_id=index-req-42 "
                              "method=/radish.v1.Index/Delete peer="));
  EXPECT_THAT(text, HasSubstr("rpc end request_id=index-req-42 "
                              "method=/radish.v1.Index/Delete "
                              "code=INVALID_ARGUMENT duration_ms="));

  // Reopened, the recovery figures show the replay of what was written.
  const int metrics_port2 = testing::FreeLoopbackPort();
  testing::Subprocess again(
      {RADISH_INDEX_BIN, "--listen=" + addr, "--data=" + data,
       absl::StrCat("--metrics_listen=127.0.0.1:", metrics_port2)},
      log);
  Samples reopened;
  for (int i = 0; i < 100; ++i) {
    if (testing::HttpGet(metrics_port2, "/metrics").ok()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  reopened = Scrape(metrics_port2);
  EXPECT_THAT(testing::FindSample(reopened, "radish_index_descriptors"),
              Optional(25.0));
  EXPECT_THAT(
      testing::FindSample(reopened, "radish_index_recovery_batches_replayed"),
      Optional(*seq));
  again.Signal(SIGTERM);
  EXPECT_EQ(again.Wait(std::chrono::seconds(15)), 0);
  std::filesystem::remove_all(data);
}

TEST(IndexObservability, RejectsABadLogLevel) {
  std::string out;
  EXPECT_EQ(
      testing::RunCommand({RADISH_INDEX_BIN, "--log_level=verbose"}, &out), 2)
      << out;
  EXPECT_THAT(out, HasSubstr("--log_level must be trace, debug, info, warn, "
                             "error or off, not 'verbose'"));
}

}  // namespace
}  // namespace radish
