// radish-index: durable descriptors and streamed top-K search (spec §2).
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "index/index.h"
#include "index/search/huge_page_array.h"
#include "index/search/search_allocator.h"
#include "index/search/spare_threads.h"
#include "index/storage/log_salvage.h"
#include "index/storage/log_verify.h"
#include "services/common/call_gate.h"
#include "services/common/log_level.h"
#include "services/common/metrics.h"
#include "services/common/observability.h"
#include "services/common/program_flags.h"
#include "services/common/server_flags.h"
#include "services/common/server_main.h"
#include "services/index/index_metrics.h"
#include "services/index/index_service.h"
#include "services/index/record_options.h"
#include "services/index/record_profile.h"
#include "spdlog/spdlog.h"

ABSL_FLAG(std::string, listen, "127.0.0.1:50052",
          "HOST:PORT to serve on (loopback by default)");
ABSL_FLAG(std::string, data, "./radish-data",
          "data directory: write-ahead log and snapshots (created if missing)");
ABSL_FLAG(std::string, prefilter,
          "flann-hc:branching=32,trees=4,leaf=100,checks=1024,walks=1,"
          "pivot_bits=auto",
          "pre-filter factory string: exact, flann-kdtree:trees=T,checks=C, "
          "flann-kmeans:branching=B,iterations=I,checks=C or "
          "flann-hc:branching=B,trees=T,leaf=L,checks=C,walks=W,pivot_bits=P "
          "(walks 1: one search over every tree; 2: two over half the trees "
          "each, the second on an idle core; pivot_bits 8: the walk steers by "
          "byte codes of the pivots, 32: by their floats, auto: 8 unless the "
          "record has a pose group)");
ABSL_FLAG(int, max_k, 10000, "largest k a search may ask for");
ABSL_FLAG(std::string, profile, "",
          "create the index with this profile (radish or paper): it then "
          "takes only that profile's records, and clients describe and "
          "search with it by default; empty: a new index takes its first "
          "records' profile. An index keeps its profile for life");
ABSL_FLAG(int, workers, 0, "search and delete workers; 0: one per core");
ABSL_FLAG(uint64_t, compact_log_bytes, uint64_t{256} << 20,
          "compact (snapshot the live set, start a new log) once the log "
          "outgrows this many bytes and the last snapshot; 0: never");
ABSL_FLAG(bool, verify, false,
          "check every log and snapshot in --data (checksums, every record "
          "decodes) without changing them, print a summary and exit: 0 when "
          "it verifies, 1 when not");
ABSL_FLAG(bool, salvage, false,
          "copy every intact record of --data into the new directory "
          "--salvage_to without changing --data, print what was recovered "
          "and what was lost (by file and byte offset) and exit: 0 when "
          "everything was copied, 3 when the copy was written with losses, "
          "1 when it failed");
ABSL_FLAG(std::string, salvage_to, "",
          "with --salvage: the data directory to write (new or empty)");
ABSL_FLAG(std::string, metrics_listen, "127.0.0.1:9152",
          "HOST:PORT serving Prometheus metrics at /metrics; empty: none");
ABSL_FLAG(bool, huge_pages, true,
          "keep the stored rows in transparent huge pages where the kernel "
          "gives them (it is asked, per range): at scale a search reads rows "
          "scattered over gigabytes, and small pages make each read wait for "
          "its address translation; false: small pages");
ABSL_FLAG(bool, lend_spare_core, true,
          "let a search use an idle core for part of its work (the "
          "pre-filter walk's distances, the candidates' bounds): the same "
          "results, sooner; the lent thread waits spinning between parts and "
          "up to 3 ms after a search, and gives the core back when another "
          "search starts; false: each search on one core");
ABSL_FLAG(int, max_message_bytes, 4 << 20,
          "largest gRPC message received or sent, in bytes");

int main(int argc, char** argv) {
  // Before any thread starts: searches over a large index need it
  // (index/search/search_allocator.h).
  const bool one_arena = radish::index::UseOneMallocArena();
  radish::BlockTerminationSignals();
  static constexpr char kUsage[] =
      "radish-index: stores radish descriptors durably and searches them "
      "over gRPC.\n"
      "Example: radish-index --listen 127.0.0.1:50052 --data ./radish-data "
      "--prefilter flann-hc:branching=32,trees=4,leaf=100,checks=1024,"
      "walks=1,pivot_bits=auto";
  radish::SetUsage(kUsage);
  radish::AcceptDashedFlagNames(argc, argv);
  if (std::optional<int> code = radish::HandleServerHelpAndVersion(
          argc, argv, "radish-index", kUsage, std::cout)) {
    return *code;
  }
  absl::ParseCommandLine(argc, argv);
  if (!radish::ApplyLogLevelFlag()) return 2;
  radish::index::SetHugePageAdvice(absl::GetFlag(FLAGS_huge_pages));
  radish::index::SpareThreads::SetLending(absl::GetFlag(FLAGS_lend_spare_core));
  if (!one_arena) {
    spdlog::warn(
        "could not limit malloc to one arena: searches over a large index "
        "run slower on threads of their own");
  }

  const int max_k = absl::GetFlag(FLAGS_max_k);
  if (max_k < 1 || max_k > 1'000'000) {
    spdlog::error("--max_k must be in 1..1000000, not {}", max_k);
    return 2;
  }
  const int max_message = absl::GetFlag(FLAGS_max_message_bytes);
  if (max_message < 64 << 10) {
    spdlog::error("--max_message_bytes must be at least 65536, not {}",
                  max_message);
    return 2;
  }
  absl::StatusOr<radish::CommonServerFlags> common =
      radish::CommonServerFlagsFromCommandLine();
  if (!common.ok()) {
    spdlog::error("{}", std::string(common.status().message()));
    return 2;
  }
  radish::CallGate gate(radish::BearerTokenChecker(common->auth_tokens),
                        common->gate_options());
  radish::index::IndexOptions options;
  options.backend.prefilter = absl::GetFlag(FLAGS_prefilter);
  radish::UseRecordLibrary(&options);
  std::optional<radish::index::IndexProfile> profile;
  if (const std::string name = absl::GetFlag(FLAGS_profile); !name.empty()) {
    absl::StatusOr<radish::index::IndexProfile> named =
        radish::IndexProfileNamed(name);
    if (!named.ok()) {
      spdlog::error("--profile: {}", std::string(named.status().message()));
      return 2;
    }
    profile = *std::move(named);
  }
  options.max_k = max_k;
  options.store.compact_log_bytes = absl::GetFlag(FLAGS_compact_log_bytes);
  const std::string data = absl::GetFlag(FLAGS_data);
  const std::string salvage_to = absl::GetFlag(FLAGS_salvage_to);
  if (absl::GetFlag(FLAGS_salvage) != !salvage_to.empty() ||
      (absl::GetFlag(FLAGS_salvage) && absl::GetFlag(FLAGS_verify))) {
    spdlog::error(
        "--salvage needs --salvage_to NEW_DIR (and the other way round), and "
        "does not go with --verify");
    return 2;
  }
  if (absl::GetFlag(FLAGS_salvage)) {
    // Reads --data without changing it; writes only the new directory.
    absl::StatusOr<radish::index::SalvageReport> report =
        radish::index::SalvageLogStore(data, salvage_to);
    if (!report.ok()) {
      spdlog::error("cannot salvage {} into {}: {}", data, salvage_to,
                    report.status().ToString());
      return report.status().code() == absl::StatusCode::kInvalidArgument ? 2
                                                                          : 1;
    }
    std::printf("%s\n", report->Summary().c_str());
    if (!report->verified) return 1;
    return report->lossless() ? 0 : 3;
  }
  if (absl::GetFlag(FLAGS_verify)) {
    // Read-only: safe on a directory a crashed server left behind.
    absl::StatusOr<radish::index::LogVerifyReport> report =
        radish::index::VerifyLogStore(data);
    if (!report.ok()) {
      spdlog::error("cannot verify {}: {}", data, report.status().ToString());
      return 1;
    }
    std::printf("%s\n", report->Summary().c_str());
    return report->ok() ? 0 : 1;
  }
  // The filters' tags are read in the same pass over the store as the rows.
  auto tags = std::make_shared<radish::TagIndex>();
  size_t untagged = 0;
  options.backend.on_load =
      [&tags, &untagged](const radish::index::DescriptorRecord& r) {
        // Stored extras that do not decode are refused by Get too; a filter
        // then misses that item rather than the service failing to start.
        if (!tags->Put(r).ok()) ++untagged;
      };
  absl::StatusOr<std::unique_ptr<radish::index::Index>> index =
      radish::index::Index::Open(data, options);
  if (!index.ok()) {
    spdlog::error("cannot open the index in {}: {}", data,
                  index.status().ToString());
    // A bad flag is a usage error; anything else is the data's.
    return index.status().code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
  }
  if (profile) {
    if (absl::Status s = (*index)->SetProfile(*profile); !s.ok()) {
      spdlog::error("--profile {} for {}: {}", profile->name, data,
                    std::string(s.message()));
      return 2;
    }
  }
  const radish::index::IndexStats stats = (*index)->Stats();
  const radish::index::RecoveryReport& rec = stats.backend.store.recovery;
  spdlog::info("opened {}: {} items, {} log batches replayed{}, pre-filter {}",
               data, stats.count, rec.batches_replayed,
               rec.snapshot_loaded ? " after a snapshot" : "",
               stats.backend.prefilter);
  spdlog::info("profile {}", stats.profile ? stats.profile->ToString()
                                           : "none yet (the first records')");
  if (rec.tail_dropped) {
    spdlog::warn("dropped a torn tail of {} bytes at byte {} of {}: {}",
                 rec.tail_dropped_bytes, rec.tail_offset, rec.tail_file,
                 rec.tail_reason);
  }
  if (stats.interrupted_load_finished) {
    spdlog::warn(
        "an interrupted bulk load (Import) was finished: its stored batches "
        "are kept and the normalisers recomputed over them; import again "
        "with --force to load the rest");
  }

  radish::Metrics metrics;
  radish::AddIndexMetrics(index->get(), metrics);
  // Metrics are secondary: a taken port costs them, not the service.
  if (absl::Status s = metrics.Serve(absl::GetFlag(FLAGS_metrics_listen));
      !s.ok()) {
    spdlog::error("{}; serving without metrics", std::string(s.message()));
  }

  radish::IndexServiceOptions service_options;
  service_options.data_dir = data;
  service_options.max_k = max_k;
  service_options.workers = absl::GetFlag(FLAGS_workers);
  service_options.max_stream_items = common->max_stream_items;
  service_options.gate = &gate;
  service_options.stream_idle_timeout = common->stream_idle_timeout;
  service_options.tags = tags;
  if (untagged > 0) {
    spdlog::warn(
        "the filters' tag index is incomplete: {} items' metadata does not "
        "decode",
        untagged);
  }
  radish::IndexService service(index->get(), service_options);

  radish::ServerOptions server;
  server.name = "radish-index";
  server.listen = absl::GetFlag(FLAGS_listen);
  server.interceptors = radish::ObservabilityInterceptors(metrics);
  server.max_message_bytes = max_message;
  server.tls = common->tls;
  server.auth_tokens_configured = gate.requires_token();
  server.connections = common->connections;
  server.accepting_work = [&] {
    return !gate.saturated() && !service.queue_full();
  };
  absl::Status s =
      radish::RunServer(server, {&service}, [&] { service.Shutdown(); });
  if (!s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  return 0;
}
