// radish.v1.Extractor over the callback API: a thin adapter that validates,
// hands the mesh to a DescriberPool worker, converts, and finishes.
#ifndef RADISH_SERVICES_EXTRACTOR_EXTRACTOR_SERVICE_H_
#define RADISH_SERVICES_EXTRACTOR_EXTRACTOR_SERVICE_H_

#include <cstdint>
#include <memory>

#include "absl/time/time.h"
#include "radish/v1/extractor.grpc.pb.h"
#include "services/common/bounded_stream_reactor.h"
#include "services/common/call_gate.h"
#include "services/common/idle_watch.h"
#include "services/extractor/describer_pool.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/extractor_metrics.h"

namespace radish {

struct ExtractorServiceOptions {
  MeshLimits mesh_limits;
  DescriptorParams defaults;  // for fields a request leaves unset
  // Items of one DescribeStream being described at once; the stream stops
  // reading until one finishes (backpressure). 0: 2 x workers.
  int stream_in_flight = 0;
  // Requests one DescribeStream may send (--max_stream_items); past it the
  // stream ends with RESOURCE_EXHAUSTED once the earlier ones are answered.
  // 0: no limit.
  int64_t max_stream_items = 0;
  // Token check and --max_concurrent_calls for every call; null: open.
  // Must outlive the service.
  CallGate* gate = nullptr;
  // Stage times and mesh sizes go here when set; must outlive the service.
  ExtractorMetrics* metrics = nullptr;
  // A DescribeStream that sends nothing for this long while nothing of it is
  // being described ends with DEADLINE_EXCEEDED; one whose client reads
  // nothing for this long is cancelled (--stream_idle_timeout). Zero: never.
  absl::Duration stream_idle_timeout = absl::ZeroDuration();
};

class ExtractorService final : public v1::Extractor::CallbackService {
 public:
  // `pool` must outlive the service.
  ExtractorService(DescriberPool* pool, ExtractorServiceOptions options);

  grpc::ServerUnaryReactor* Describe(grpc::CallbackServerContext* context,
                                     const v1::DescribeRequest* request,
                                     v1::DescribeResponse* response) override;

  grpc::ServerBidiReactor<v1::DescribeStreamRequest,
                          v1::DescribeStreamResponse>*
  DescribeStream(grpc::CallbackServerContext* context) override;

  grpc::ServerUnaryReactor* RenderViews(
      grpc::CallbackServerContext* context,
      const v1::RenderViewsRequest* request,
      v1::RenderViewsResponse* response) override;

  grpc::ServerUnaryReactor* RenderThumbnail(
      grpc::CallbackServerContext* context,
      const v1::RenderThumbnailRequest* request,
      v1::RenderThumbnailResponse* response) override;

 private:
  DescriberPool* pool_;
  ExtractorServiceOptions options_;
  std::unique_ptr<IdleWatch> idle_watch_;  // null: no idle timeout
  BoundedStreamOptions stream_options_;    // DescribeStream's
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_EXTRACTOR_SERVICE_H_
