#include "services/extractor/extractor_service.h"

#include <chrono>
#include <memory>
#include <string>
#include <utility>

#include "services/common/status_to_grpc.h"
#include "services/extractor/describe_request.h"

namespace radish {
namespace {

using StreamRequest = v1::DescribeStreamRequest;
using StreamResponse = v1::DescribeStreamResponse;

// Runs `work` on a pool worker and finishes the unary call with its status;
// a full queue finishes it at once with RESOURCE_EXHAUSTED.
grpc::ServerUnaryReactor* RunUnary(
    grpc::CallbackServerContext* context, DescriberPool* pool, CallGate* gate,
    std::function<absl::Status(Describer&)> work) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<CallGate::Ticket> ticket = AdmitCall(gate, *context);
  if (!ticket.ok()) {
    reactor->Finish(ToGrpcStatus(ticket.status()));
    return reactor;
  }
  // The task holds the ticket until it has finished the call.
  absl::Status queued =
      pool->Submit([context, reactor, work = std::move(work),
                    ticket = *std::move(ticket)](Describer& describer) {
        absl::Status s = CheckCallAlive(context);
        if (s.ok()) s = work(describer);
        reactor->Finish(ToGrpcStatus(s));
      });
  if (!queued.ok()) reactor->Finish(ToGrpcStatus(queued));
  return reactor;
}

void SetItemError(const absl::Status& s, StreamResponse* response) {
  response->clear_record();
  response->clear_poses();
  ToItemError(s, response->mutable_error());
}

// One DescribeStream item, on a pool worker: its descriptor, or its error.
StreamResponse DescribeItem(grpc::CallbackServerContext* context,
                            Describer& describer, const StreamRequest& request,
                            const ExtractorServiceOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  StreamResponse response;
  response.set_tag(request.tag());
  absl::Status s = CheckCallAlive(context);
  if (s.ok()) {
    s = DescribeInto(
        describer, request.mesh(), request.params(), request.poses(),
        request.descriptor_kind(), options.defaults, options.mesh_limits,
        response.mutable_record(), response.mutable_poses(), options.metrics);
  }
  if (!s.ok()) SetItemError(s, &response);
  response.set_elapsed_ms(std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - start)
                              .count());
  return response;
}

}  // namespace

ExtractorService::ExtractorService(DescriberPool* pool,
                                   ExtractorServiceOptions options)
    : pool_(pool), options_(std::move(options)) {
  if (options_.stream_in_flight <= 0) {
    options_.stream_in_flight = 2 * pool_->workers();
  }
  if (options_.stream_idle_timeout > absl::ZeroDuration()) {
    idle_watch_ = std::make_unique<IdleWatch>(options_.stream_idle_timeout);
  }
  stream_options_ = {.max_in_flight = options_.stream_in_flight,
                     .max_items = options_.max_stream_items,
                     .order = StreamOrder::kCompletion,
                     .idle_watch = idle_watch_.get()};
}

grpc::ServerUnaryReactor* ExtractorService::Describe(
    grpc::CallbackServerContext* context, const v1::DescribeRequest* request,
    v1::DescribeResponse* response) {
  return RunUnary(
      context, pool_, options_.gate, [this, request, response](Describer& d) {
        return DescribeInto(d, request->mesh(), request->params(),
                            request->poses(), request->descriptor_kind(),
                            options_.defaults, options_.mesh_limits,
                            response->mutable_record(),
                            response->mutable_poses(), options_.metrics);
      });
}

grpc::ServerBidiReactor<v1::DescribeStreamRequest, v1::DescribeStreamResponse>*
ExtractorService::DescribeStream(grpc::CallbackServerContext* context) {
  using Reactor = BoundedStreamReactor<StreamRequest, StreamResponse>;
  // Each item goes to a worker; a failed one becomes an ItemError response
  // and the stream goes on. Responses go out as items finish (they carry
  // the request's tag).
  return Reactor::Start(
      context, options_.gate, stream_options_,
      [this, context](uint64_t, StreamRequest request,
                      Reactor::Reply reply) -> absl::Status {
        const std::string tag = request.tag();
        absl::Status queued = pool_->Submit(
            [this, context, request = std::move(request),
             reply](Describer& describer) {
              reply(DescribeItem(context, describer, request, options_));
            },
            /*bypass_limit=*/true);  // bounded by max_in_flight instead
        if (!queued.ok()) {
          StreamResponse response;
          response.set_tag(tag);
          SetItemError(queued, &response);
          reply(std::move(response));
        }
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* ExtractorService::RenderViews(
    grpc::CallbackServerContext* context, const v1::RenderViewsRequest* request,
    v1::RenderViewsResponse* response) {
  return RunUnary(
      context, pool_, options_.gate, [this, request, response](Describer& d) {
        return RenderInto(d, *request, options_.defaults, options_.mesh_limits,
                          response, options_.metrics);
      });
}

grpc::ServerUnaryReactor* ExtractorService::RenderThumbnail(
    grpc::CallbackServerContext* context,
    const v1::RenderThumbnailRequest* request,
    v1::RenderThumbnailResponse* response) {
  // On a worker like the others, so thumbnails share the render queue's
  // bound; the thumbnail draws on its own CPU rasteriser, not the worker's.
  return RunUnary(context, pool_, options_.gate,
                  [this, request, response](Describer&) {
                    return ThumbnailInto(*request, options_.mesh_limits,
                                         response, options_.metrics);
                  });
}

}  // namespace radish
