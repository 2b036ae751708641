// load_gen: many concurrent clients against one radish-index over gRPC.
//
//   load_gen [--address HOST:PORT [--server_pid PID]] [--index_bin PATH]
//            [--preload N] [--search_clients S] [--insert_clients M]
//            [--insert_batch B] [--insert_ids N] [--seconds T] [--k K]
//            [--deadline_ms D]
//            [--json]
//
// Without --address it starts --index_bin on a free loopback port over a
// fresh data directory under /tmp, and stops it (SIGTERM) at the end. It
// preloads N synthetic descriptors (clustered: 64 random centres plus
// multiplicative noise, so neighbours are not all equidistant), then runs S
// search clients (each a loop of top-K searches by a fresh descriptor) and
// M insert clients (each a loop of Insert streams of B new items, or with
// --insert_ids N upserts cycling through N ids per client) for T
// seconds. Every call has a deadline of D ms. It reports calls, failures by
// gRPC code (an Insert item refused counts as a failure of its code), p50
// and p99 latency per method, qps, and the server's VmRSS from
// /proc/PID/status sampled each second (start, end, max). With --json the
// last line is one JSON object.
#include <grpcpp/grpcpp.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "radish/v1/index.grpc.pb.h"
#include "services/common/descriptor_convert.h"
#include "services/extractor/descriptor/record/descriptor.h"
#include "tests/bench/bench_util.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/subprocess.h"

ABSL_FLAG(std::string, address, "",
          "radish-index to load; empty: start --index_bin");
ABSL_FLAG(int, server_pid, 0, "with --address: the server's pid, for RSS");
ABSL_FLAG(std::string, index_bin, RADISH_INDEX_BIN, "radish-index to start");
ABSL_FLAG(int, preload, 10000, "descriptors inserted before the load");
ABSL_FLAG(int, search_clients, 64, "concurrent search clients");
ABSL_FLAG(int, insert_clients, 4, "concurrent insert clients");
ABSL_FLAG(int, insert_batch, 16, "items per Insert stream");
ABSL_FLAG(int, seconds, 60, "load duration");
ABSL_FLAG(int, insert_ids, 0,
          "0: inserters write new ids; N > 0: they upsert ids from a pool of N "
          "per client, so the stored count levels off (a leak then shows as "
          "growing memory)");
ABSL_FLAG(int, k, 10, "results per search");
ABSL_FLAG(int, deadline_ms, 10000, "deadline of every call");
ABSL_FLAG(bool, json, false, "print a JSON summary as the last line");

namespace radish::bench {
namespace {

using Clock = std::chrono::steady_clock;

// Synthetic descriptors with the default parameters' sizes.
class Generator {
 public:
  explicit Generator(uint64_t seed) : rng_(seed) {
    std::mt19937_64 centres_rng(1);  // the same centres for every client
    std::uniform_real_distribution<float> g(0.0f, 0.1f), l(0.0f, 1.0f);
    for (int c = 0; c < 64; ++c) {
      std::vector<float> gc(params_.global_size()), lc(params_.local_size());
      for (float& v : gc) v = g(centres_rng);
      for (float& v : lc) v = l(centres_rng);
      centres_.emplace_back(std::move(gc), std::move(lc));
    }
  }

  v1::Descriptor Next() {
    const auto& [gc, lc] = centres_[rng_() % centres_.size()];
    std::normal_distribution<float> noise(1.0f, 0.1f);
    v1::Descriptor d;
    d.set_version(kDescriptorVersion);
    ParamsToProto(params_, d.mutable_params());
    for (float v : gc) d.add_global(std::max(0.0f, v * noise(rng_)));
    for (float v : lc) d.add_local(std::max(0.0f, v * noise(rng_)));
    return d;
  }

 private:
  DescriptorParams params_;
  std::mt19937_64 rng_;
  std::vector<std::pair<std::vector<float>, std::vector<float>>> centres_;
};

// Latencies and failures of one method, merged from every client.
struct MethodStats {
  std::vector<double> latency_ms;  // successful calls
  std::map<std::string, uint64_t> failures;
  uint64_t calls = 0;
  uint64_t items = 0;  // inserted items acknowledged
  void Merge(const MethodStats& o) {
    latency_ms.insert(latency_ms.end(), o.latency_ms.begin(),
                      o.latency_ms.end());
    for (const auto& [code, n] : o.failures) failures[code] += n;
    calls += o.calls;
    items += o.items;
  }
  uint64_t failed() const {
    uint64_t n = 0;
    for (const auto& [code, c] : failures) n += c;
    return n;
  }
};

std::string CodeName(grpc::StatusCode code) {
  static const char* kNames[] = {"OK",
                                 "CANCELLED",
                                 "UNKNOWN",
                                 "INVALID_ARGUMENT",
                                 "DEADLINE_EXCEEDED",
                                 "NOT_FOUND",
                                 "ALREADY_EXISTS",
                                 "PERMISSION_DENIED",
                                 "RESOURCE_EXHAUSTED",
                                 "FAILED_PRECONDITION",
                                 "ABORTED",
                                 "OUT_OF_RANGE",
                                 "UNIMPLEMENTED",
                                 "INTERNAL",
                                 "UNAVAILABLE",
                                 "DATA_LOSS",
                                 "UNAUTHENTICATED"};
  const int i = static_cast<int>(code);
  return i >= 0 && i < 17 ? kNames[i] : absl::StrCat("CODE_", i);
}

std::chrono::system_clock::time_point Deadline() {
  return std::chrono::system_clock::now() +
         std::chrono::milliseconds(absl::GetFlag(FLAGS_deadline_ms));
}

// One Insert stream of `items`; per-item refusals count as failures.
void InsertCall(v1::Index::Stub* stub,
                const std::vector<v1::InsertRequest>& items,
                MethodStats* stats) {
  const auto start = Clock::now();
  grpc::ClientContext ctx;
  ctx.set_deadline(Deadline());
  auto stream = stub->Insert(&ctx);
  for (const auto& r : items) {
    if (!stream->Write(r)) break;
  }
  stream->WritesDone();
  v1::InsertResponse response;
  uint64_t refused = 0, acked = 0;
  while (stream->Read(&response)) {
    if (response.has_error()) {
      ++refused;
      ++stats->failures[CodeName(
          static_cast<grpc::StatusCode>(response.error().code()))];
    } else {
      ++acked;
    }
  }
  grpc::Status s = stream->Finish();
  ++stats->calls;
  stats->items += acked;
  if (!s.ok()) {
    ++stats->failures[CodeName(s.error_code())];
  } else if (refused == 0 && acked == items.size()) {
    stats->latency_ms.push_back(
        std::chrono::duration<double, std::milli>(Clock::now() - start)
            .count());
  }
}

void SearchCall(v1::Index::Stub* stub, const v1::Descriptor& query,
                MethodStats* stats) {
  const auto start = Clock::now();
  v1::SearchRequest request;
  *request.mutable_record() = query;
  request.set_k(static_cast<uint32_t>(absl::GetFlag(FLAGS_k)));
  grpc::ClientContext ctx;
  ctx.set_deadline(Deadline());
  auto reader = stub->Search(&ctx, request);
  v1::SearchResponse m;
  size_t results = 0;
  while (reader->Read(&m)) results += static_cast<size_t>(m.results_size());
  grpc::Status s = reader->Finish();
  ++stats->calls;
  if (!s.ok()) {
    ++stats->failures[CodeName(s.error_code())];
  } else if (results == 0) {
    ++stats->failures["EMPTY_RESULT"];
  } else {
    stats->latency_ms.push_back(
        std::chrono::duration<double, std::milli>(Clock::now() - start)
            .count());
  }
}

// VmRSS of `pid` in KiB, 0 when unreadable.
uint64_t RssKib(int pid) {
  std::ifstream in(absl::StrCat("/proc/", pid, "/status"));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6));
  }
  return 0;
}

std::string FailuresJson(const MethodStats& m) {
  std::vector<std::string> parts;
  for (const auto& [code, n] : m.failures) {
    parts.push_back(absl::StrCat("\"", code, "\":", n));
  }
  return absl::StrCat("{", absl::StrJoin(parts, ","), "}");
}

int Run() {
  const int seconds = absl::GetFlag(FLAGS_seconds);
  const int searchers = absl::GetFlag(FLAGS_search_clients);
  const int inserters = absl::GetFlag(FLAGS_insert_clients);
  const int batch = std::max(1, absl::GetFlag(FLAGS_insert_batch));
  std::string address = absl::GetFlag(FLAGS_address);
  int pid = absl::GetFlag(FLAGS_server_pid);
  std::unique_ptr<testing::Subprocess> server;
  std::string data;
  if (address.empty()) {
    address = absl::StrCat("127.0.0.1:", testing::FreeLoopbackPort());
    data = absl::StrCat("/tmp/radish-load-gen-", ::getpid());
    std::filesystem::remove_all(data);
    server = std::make_unique<testing::Subprocess>(
        std::vector<std::string>{absl::GetFlag(FLAGS_index_bin),
                                 "--listen=" + address, "--data=" + data,
                                 "--metrics_listen="},
        data + ".log");
    pid = server->pid();
  }
  // A few channels: one HTTP/2 connection would serialise on one socket.
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  std::vector<std::unique_ptr<v1::Index::Stub>> stubs;
  for (int i = 0; i < 4; ++i) {
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);  // a connection each
    channels.push_back(grpc::CreateCustomChannel(
        address, grpc::InsecureChannelCredentials(), args));
    stubs.push_back(v1::Index::NewStub(channels.back()));
  }
  bool healthy = false;
  for (int i = 0; i < 200 && !healthy; ++i) {
    absl::StatusOr<int> h =
        testing::HealthCheck(channels[0], std::chrono::milliseconds(200));
    healthy = h.ok() && *h == 1;
    if (!healthy) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!healthy) {
    std::fprintf(stderr, "no healthy radish-index at %s\n", address.c_str());
    return 1;
  }

  // Preload.
  const int preload = absl::GetFlag(FLAGS_preload);
  const auto preload_start = Clock::now();
  {
    Generator gen(7);
    MethodStats preload_stats;
    for (int i = 0; i < preload; i += 256) {
      std::vector<v1::InsertRequest> items;
      for (int j = i; j < std::min(preload, i + 256); ++j) {
        v1::InsertRequest r;
        r.set_id(absl::StrCat("pre", j));
        *r.mutable_record() = gen.Next();
        r.set_upsert(true);
        items.push_back(std::move(r));
      }
      InsertCall(stubs[0].get(), items, &preload_stats);
    }
    if (preload_stats.failed() > 0) {
      std::fprintf(stderr, "preload: %llu failures\n",
                   static_cast<unsigned long long>(preload_stats.failed()));
      return 1;
    }
  }
  const double preload_s =
      std::chrono::duration<double>(Clock::now() - preload_start).count();

  // Load.
  std::atomic<bool> stop{false};
  std::vector<MethodStats> search_stats(searchers), insert_stats(inserters);
  std::vector<std::thread> threads;
  const auto load_start = Clock::now();
  for (int c = 0; c < searchers; ++c) {
    threads.emplace_back([&, c] {
      Generator gen(1000 + c);
      while (!stop)
        SearchCall(stubs[c % 4].get(), gen.Next(), &search_stats[c]);
    });
  }
  const int insert_ids = absl::GetFlag(FLAGS_insert_ids);
  for (int c = 0; c < inserters; ++c) {
    threads.emplace_back([&, c] {
      Generator gen(5000 + c);
      for (uint64_t n = 0; !stop; ++n) {
        std::vector<v1::InsertRequest> items;
        for (int j = 0; j < batch; ++j) {
          v1::InsertRequest r;
          if (insert_ids > 0) {
            r.set_id(absl::StrCat("load", c, "_", (n * batch + j) % insert_ids));
            r.set_upsert(true);
          } else {
            r.set_id(absl::StrCat("load", c, "_", n, "_", j));
          }
          *r.mutable_record() = gen.Next();
          items.push_back(std::move(r));
        }
        InsertCall(stubs[c % 4].get(), items, &insert_stats[c]);
      }
    });
  }
  std::vector<uint64_t> rss;
  if (pid > 0) rss.push_back(RssKib(pid));
  while (Clock::now() - load_start < std::chrono::seconds(seconds)) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    if (pid > 0) rss.push_back(RssKib(pid));
  }
  stop = true;
  for (auto& t : threads) t.join();
  const double load_s =
      std::chrono::duration<double>(Clock::now() - load_start).count();

  MethodStats search, insert;
  for (const auto& s : search_stats) search.Merge(s);
  for (const auto& s : insert_stats) insert.Merge(s);
  const uint64_t rss_start = rss.empty() ? 0 : rss.front();
  const uint64_t rss_end = rss.empty() ? 0 : rss.back();
  const uint64_t rss_max =
      rss.empty() ? 0 : *std::max_element(rss.begin(), rss.end());

  std::printf("machine: %u cores, %s\n", std::thread::hardware_concurrency(),
              CpuModel().c_str());
  std::printf("preload: %d descriptors in %.1f s\n", preload, preload_s);
  std::printf(
      "load: %d search + %d insert clients (streams of %d) for %.1f s\n",
      searchers, inserters, batch, load_s);
  for (const auto& [name, m] :
       {std::pair<const char*, const MethodStats&>{"Search", search},
        {"Insert", insert}}) {
    std::printf(
        "%s: %llu calls, %llu failed %s, %.1f calls/s, p50 %.2f ms, p99 %.2f "
        "ms\n",
        name, static_cast<unsigned long long>(m.calls),
        static_cast<unsigned long long>(m.failed()), FailuresJson(m).c_str(),
        m.calls / load_s, Percentile(m.latency_ms, 0.5),
        Percentile(m.latency_ms, 0.99));
  }
  std::printf("inserted during the load: %llu items (%.1f items/s)\n",
              static_cast<unsigned long long>(insert.items),
              insert.items / load_s);
  std::printf(
      "server RSS: start %.1f MiB, end %.1f MiB, max %.1f MiB (%zu samples)\n",
      rss_start / 1024.0, rss_end / 1024.0, rss_max / 1024.0, rss.size());
  // Every tenth sample, to see whether memory levels off once the stored
  // count does.
  std::string rss_series;
  for (size_t i = 0; i < rss.size(); i += 10) {
    absl::StrAppend(&rss_series, rss_series.empty() ? "" : ",", rss[i]);
  }
  std::printf("server RSS every 10 s (KiB): %s\n", rss_series.c_str());

  if (server != nullptr) {
    server->Signal(SIGTERM);
    server->Wait(std::chrono::seconds(30));
    std::filesystem::remove_all(data);
  }
  if (absl::GetFlag(FLAGS_json)) {
    std::printf(
        "{\"cores\":%u,\"cpu\":\"%s\",\"preload\":%d,\"search_clients\":%d,"
        "\"insert_clients\":%d,\"insert_batch\":%d,\"seconds\":%.1f,"
        "\"search_calls\":%llu,\"search_failures\":%s,\"search_qps\":%.1f,"
        "\"search_p50_ms\":%.3f,\"search_p99_ms\":%.3f,"
        "\"insert_calls\":%llu,\"insert_failures\":%s,\"insert_items\":%llu,"
        "\"insert_items_per_s\":%.1f,\"insert_p50_ms\":%.3f,"
        "\"insert_p99_ms\":%.3f,\"rss_start_kib\":%llu,\"rss_end_kib\":%llu,"
        "\"rss_max_kib\":%llu,\"rss_every_10s_kib\":[%s]}\n",
        std::thread::hardware_concurrency(), CpuModel().c_str(), preload,
        searchers, inserters, batch, load_s,
        static_cast<unsigned long long>(search.calls),
        FailuresJson(search).c_str(), search.calls / load_s,
        Percentile(search.latency_ms, 0.5), Percentile(search.latency_ms, 0.99),
        static_cast<unsigned long long>(insert.calls),
        FailuresJson(insert).c_str(),
        static_cast<unsigned long long>(insert.items), insert.items / load_s,
        Percentile(insert.latency_ms, 0.5), Percentile(insert.latency_ms, 0.99),
        static_cast<unsigned long long>(rss_start),
        static_cast<unsigned long long>(rss_end),
        static_cast<unsigned long long>(rss_max), rss_series.c_str());
  }
  return search.failed() + insert.failed() == 0 ? 0 : 3;
}

}  // namespace
}  // namespace radish::bench

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "load_gen: concurrent search and insert clients against radish-index.\n"
      "Example: load_gen --preload 10000 --search_clients 64 "
      "--insert_clients 4 --seconds 60 --json");
  absl::ParseCommandLine(argc, argv);
  return radish::bench::Run();
}
