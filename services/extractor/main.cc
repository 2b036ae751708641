// radish-extractor: the stateless mesh -> descriptor service (spec §2).
#include <iostream>
#include <optional>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "services/common/call_gate.h"
#include "services/common/log_level.h"
#include "services/common/metrics.h"
#include "services/common/observability.h"
#include "services/common/program_flags.h"
#include "services/common/server_flags.h"
#include "services/common/server_main.h"
#include "services/extractor/describer_pool.h"
#include "services/extractor/descriptor/record/profile.h"
#include "services/extractor/extractor_metrics.h"
#include "services/extractor/extractor_service.h"
#include "spdlog/spdlog.h"

ABSL_FLAG(std::string, listen, "127.0.0.1:50051",
          "HOST:PORT to serve on (loopback by default)");
ABSL_FLAG(int, workers, 0,
          "render workers, each with its own renderer; 0: one per core");
ABSL_FLAG(int, queue_depth, 0,
          "meshes that may wait for a worker before calls get "
          "RESOURCE_EXHAUSTED; 0: 4 x workers");
ABSL_FLAG(std::string, renderer, "auto",
          "auto (EGL on a GPU, the CPU rasteriser otherwise), egl or cpu");
ABSL_FLAG(int64_t, max_mesh_bytes, 256ll << 20,
          "largest mesh file accepted, in bytes");
ABSL_FLAG(int64_t, max_faces, 5'000'000,
          "most triangles a mesh may have after triangulation");
ABSL_FLAG(int64_t, max_message_bytes, 0,
          "largest gRPC message received or sent, in bytes; 0: "
          "--max_mesh_bytes + 1 MiB (room for the largest mesh)");
ABSL_FLAG(std::string, profile, radish::kDefaultProfile,
          "the profile (radish or paper) whose descriptor parameters a "
          "request's unset fields take");
ABSL_FLAG(std::string, metrics_listen, "127.0.0.1:9151",
          "HOST:PORT serving Prometheus metrics at /metrics; empty: none");

int main(int argc, char** argv) {
  radish::BlockTerminationSignals();
  static constexpr char kUsage[] =
      "radish-extractor: turns meshes into radish descriptors over gRPC.\n"
      "Example: radish-extractor --listen 127.0.0.1:50051 --workers 2";
  radish::SetUsage(kUsage);
  radish::AcceptDashedFlagNames(argc, argv);
  if (std::optional<int> code = radish::HandleServerHelpAndVersion(
          argc, argv, "radish-extractor", kUsage, std::cout)) {
    return *code;
  }
  absl::ParseCommandLine(argc, argv);
  if (!radish::ApplyLogLevelFlag()) return 2;

  radish::RendererKind kind;
  if (!radish::ParseRendererKind(absl::GetFlag(FLAGS_renderer), &kind)) {
    spdlog::error("--renderer must be auto, egl or cpu, not '{}'",
                  absl::GetFlag(FLAGS_renderer));
    return 2;
  }
  absl::StatusOr<radish::Profile> profile =
      radish::ProfileNamed(absl::GetFlag(FLAGS_profile));
  if (!profile.ok()) {
    spdlog::error("--profile: {}", std::string(profile.status().message()));
    return 2;
  }
  const int64_t max_bytes = absl::GetFlag(FLAGS_max_mesh_bytes);
  const int64_t max_faces = absl::GetFlag(FLAGS_max_faces);
  if (max_bytes <= 0 || max_faces <= 0 || max_bytes > (1ll << 31) - (2 << 20)) {
    spdlog::error("--max_mesh_bytes must be in (0, 2 GiB) and --max_faces > 0");
    return 2;
  }
  // Room for the largest mesh plus the message's own fields.
  int64_t max_message = absl::GetFlag(FLAGS_max_message_bytes);
  if (max_message == 0) max_message = max_bytes + (1 << 20);
  if (max_message < max_bytes || max_message >= (1ll << 31)) {
    spdlog::error(
        "--max_message_bytes {} must be in [--max_mesh_bytes {}, 2 GiB): a "
        "mesh that size must fit in one message",
        max_message, max_bytes);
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

  absl::StatusOr<std::unique_ptr<radish::DescriberPool>> pool =
      radish::DescriberPool::Create(
          {.workers = absl::GetFlag(FLAGS_workers),
           .queue_depth = absl::GetFlag(FLAGS_queue_depth),
           .renderer = kind});
  if (!pool.ok()) {
    spdlog::error("cannot start render workers: {}", pool.status().ToString());
    return 1;
  }
  spdlog::info("{} render workers, renderer {}, queue depth {}",
               (*pool)->workers(), (*pool)->renderer_name(),
               (*pool)->queue_depth());

  radish::Metrics metrics;
  radish::ExtractorMetrics extractor_metrics(metrics.registry());
  metrics.AddScrapeTimeCollector([p = pool->get()] {
    return std::vector<prometheus::MetricFamily>{radish::GaugeFamily(
        "radish_extract_queue_depth",
        "meshes waiting for a render worker (unary calls and stream items)",
        p->queued())};
  });
  // Metrics are secondary: a taken port costs them, not the service.
  if (absl::Status s = metrics.Serve(absl::GetFlag(FLAGS_metrics_listen));
      !s.ok()) {
    spdlog::error("{}; serving without metrics", std::string(s.message()));
  }

  radish::ExtractorServiceOptions options;
  options.defaults = profile->params;
  options.mesh_limits.max_bytes = static_cast<uint64_t>(max_bytes);
  options.mesh_limits.max_faces = static_cast<uint64_t>(max_faces);
  options.max_stream_items = common->max_stream_items;
  options.gate = &gate;
  options.metrics = &extractor_metrics;
  options.stream_idle_timeout = common->stream_idle_timeout;
  radish::ExtractorService service(pool->get(), options);

  radish::ServerOptions server;
  server.name = "radish-extractor";
  server.listen = absl::GetFlag(FLAGS_listen);
  server.max_message_bytes = static_cast<int>(max_message);
  server.tls = common->tls;
  server.auth_tokens_configured = gate.requires_token();
  server.connections = common->connections;
  server.accepting_work = [&, p = pool->get()] {
    return !gate.saturated() && !p->full();
  };
  server.interceptors = radish::ObservabilityInterceptors(metrics);
  absl::Status s =
      radish::RunServer(server, {&service}, [&] { (*pool)->Shutdown(); });
  if (!s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  return 0;
}
