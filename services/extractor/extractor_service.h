// radish.v1.Extractor over the callback API: a thin adapter that validates,
// hands the mesh to a DescriberPool worker, converts, and finishes.
#ifndef RADISH_SERVICES_EXTRACTOR_EXTRACTOR_SERVICE_H_
#define RADISH_SERVICES_EXTRACTOR_EXTRACTOR_SERVICE_H_

#include "radish/v1/extractor.grpc.pb.h"
#include "services/extractor/describer_pool.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

struct ExtractorServiceOptions {
  MeshLimits mesh_limits;
  DescriptorParams defaults;  // for fields a request leaves unset
  // Items of one DescribeStream being described at once; the stream stops
  // reading until one finishes (backpressure). 0: 2 x workers.
  int stream_in_flight = 0;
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

 private:
  DescriberPool* pool_;
  ExtractorServiceOptions options_;
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_EXTRACTOR_SERVICE_H_
