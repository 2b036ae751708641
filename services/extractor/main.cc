// radish-extractor: the stateless mesh -> descriptor service (SPEC §2).
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "services/common/server_main.h"
#include "services/extractor/describer_pool.h"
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

int main(int argc, char** argv) {
  radish::BlockTerminationSignals();
  radish::SetUsage(
      "radish-extractor: turns meshes into radish descriptors over gRPC.\n"
      "Example: radish-extractor --listen 127.0.0.1:50051 --workers 2");
  absl::ParseCommandLine(argc, argv);

  radish::RendererKind kind;
  if (!radish::ParseRendererKind(absl::GetFlag(FLAGS_renderer), &kind)) {
    spdlog::error("--renderer must be auto, egl or cpu, not '{}'",
                  absl::GetFlag(FLAGS_renderer));
    return 2;
  }
  const int64_t max_bytes = absl::GetFlag(FLAGS_max_mesh_bytes);
  const int64_t max_faces = absl::GetFlag(FLAGS_max_faces);
  if (max_bytes <= 0 || max_faces <= 0 || max_bytes > (1ll << 31) - (2 << 20)) {
    spdlog::error("--max_mesh_bytes must be in (0, 2 GiB) and --max_faces > 0");
    return 2;
  }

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

  radish::ExtractorServiceOptions options;
  options.mesh_limits.max_bytes = static_cast<uint64_t>(max_bytes);
  options.mesh_limits.max_faces = static_cast<uint64_t>(max_faces);
  radish::ExtractorService service(pool->get(), options);

  radish::ServerOptions server;
  server.name = "radish-extractor";
  server.listen = absl::GetFlag(FLAGS_listen);
  // Room for the largest mesh plus the message's own fields.
  server.max_message_bytes = static_cast<int>(max_bytes + (1 << 20));
  absl::Status s =
      radish::RunServer(server, {&service}, [&] { (*pool)->Shutdown(); });
  if (!s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  return 0;
}
