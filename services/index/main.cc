// radish-index: durable descriptors and streamed top-K search (SPEC §2).
#include <memory>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "index/index.h"
#include "services/common/server_main.h"
#include "services/index/index_service.h"
#include "spdlog/spdlog.h"

ABSL_FLAG(std::string, listen, "127.0.0.1:50052",
          "HOST:PORT to serve on (loopback by default)");
ABSL_FLAG(std::string, data, "./radish-data",
          "data directory: write-ahead log and snapshots (created if missing)");
ABSL_FLAG(std::string, prefilter,
          "flann-hc:branching=32,trees=4,leaf=100,checks=1024",
          "pre-filter factory string: exact, flann-kdtree:trees=T,checks=C, "
          "flann-kmeans:branching=B,iterations=I,checks=C or "
          "flann-hc:branching=B,trees=T,leaf=L,checks=C");
ABSL_FLAG(int, max_k, 10000, "largest k a search may ask for");
ABSL_FLAG(int, workers, 0, "search and delete workers; 0: one per core");

int main(int argc, char** argv) {
  radish::BlockTerminationSignals();
  radish::SetUsage(
      "radish-index: stores radish descriptors durably and searches them "
      "over gRPC.\n"
      "Example: radish-index --listen 127.0.0.1:50052 --data ./radish-data "
      "--prefilter flann-hc:branching=32,trees=4,leaf=100,checks=1024");
  absl::ParseCommandLine(argc, argv);

  const int max_k = absl::GetFlag(FLAGS_max_k);
  if (max_k < 1 || max_k > 1'000'000) {
    spdlog::error("--max_k must be in 1..1000000, not {}", max_k);
    return 2;
  }
  radish::index::IndexOptions options;
  options.prefilter = absl::GetFlag(FLAGS_prefilter);
  options.max_k = max_k;
  const std::string data = absl::GetFlag(FLAGS_data);
  absl::StatusOr<std::unique_ptr<radish::index::Index>> index =
      radish::index::Index::Open(data, options);
  if (!index.ok()) {
    spdlog::error("cannot open the index in {}: {}", data,
                  index.status().ToString());
    // A bad flag is a usage error; anything else is the data's.
    return index.status().code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
  }
  const radish::index::IndexStats stats = (*index)->Stats();
  const radish::index::RecoveryReport& rec = stats.store.recovery;
  spdlog::info("opened {}: {} items, {} log batches replayed{}, pre-filter {}",
               data, stats.count, rec.batches_replayed,
               rec.snapshot_loaded ? " after a snapshot" : "", stats.prefilter);
  if (rec.tail_dropped) {
    spdlog::warn("dropped a torn tail of {} bytes at byte {} of {}: {}",
                 rec.tail_dropped_bytes, rec.tail_offset, rec.tail_file,
                 rec.tail_reason);
  }

  radish::IndexServiceOptions service_options;
  service_options.data_dir = data;
  service_options.max_k = max_k;
  service_options.workers = absl::GetFlag(FLAGS_workers);
  radish::IndexService service(index->get(), service_options);

  radish::ServerOptions server;
  server.name = "radish-index";
  server.listen = absl::GetFlag(FLAGS_listen);
  absl::Status s =
      radish::RunServer(server, {&service}, [&] { service.Shutdown(); });
  if (!s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  return 0;
}
