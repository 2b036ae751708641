#include "tests/testing/in_process_services.h"

#include <chrono>
#include <utility>

#include "services/index/record_options.h"
#include "tests/testing/loopback_server.h"

namespace radish::testing {

absl::Status InProcessServices::Start(const std::string& data_dir) {
  absl::StatusOr<std::unique_ptr<DescriberPool>> pool = DescriberPool::Create(
      {.workers = 2, .queue_depth = 0, .renderer = RendererKind::kCpu});
  if (!pool.ok()) return pool.status();
  pool_ = *std::move(pool);
  extractor_service_ = std::make_unique<ExtractorService>(
      pool_.get(), ExtractorServiceOptions{});
  extractor_server_ =
      ServeOnLoopback(extractor_service_.get(), &extractor_address_);
  if (extractor_server_ == nullptr) {
    return absl::UnavailableError("the extractor cannot listen on loopback");
  }
  index::IndexOptions options;
  options.max_k = 100;
  UseRecordLibrary(&options);
  absl::StatusOr<std::unique_ptr<index::Index>> index =
      index::Index::Open(data_dir, options);
  if (!index.ok()) return index.status();
  index_ = *std::move(index);
  IndexServiceOptions service_options;
  service_options.data_dir = data_dir;
  service_options.max_k = 100;
  service_options.workers = 2;
  index_service_ =
      std::make_unique<IndexService>(index_.get(), service_options);
  index_server_ = ServeOnLoopback(index_service_.get(), &index_address_);
  if (index_server_ == nullptr) {
    return absl::UnavailableError("the index cannot listen on loopback");
  }
  return absl::OkStatus();
}

InProcessServices::~InProcessServices() {
  for (grpc::Server* s : {extractor_server_.get(), index_server_.get()}) {
    if (s != nullptr) s->Shutdown(std::chrono::system_clock::now());
  }
  if (index_service_) index_service_->Shutdown();
  if (pool_) pool_->Shutdown();
  extractor_server_.reset();
  index_server_.reset();
  extractor_service_.reset();
  index_service_.reset();
  pool_.reset();
  index_.reset();
}

}  // namespace radish::testing
