// The work of one extractor request, on a worker thread: check the call is
// still wanted, read the mesh, resolve the parameters, describe or render
// (the 13 views, or a thumbnail).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIBE_REQUEST_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIBE_REQUEST_H_

#include <google/protobuf/repeated_ptr_field.h>
#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "radish/v1/extractor.pb.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/extractor_metrics.h"

namespace radish {

// DeadlineExceededError or CancelledError when the call is no longer wanted.
absl::Status CheckCallAlive(grpc::CallbackServerContext* context);

absl::StatusOr<Mesh> ReadRequestMesh(const v1::MeshData& data,
                                     const MeshLimits& limits);

// `metrics`, when not null, receives the read time, face count and (for
// DescribeInto) the pipeline's stage times.
//
// `poses` is DescribeRequest.poses: 0 or 1 fills `out` alone; 24 or 48 also
// fills `poses_out` with one record per cube-group pose (DescribePoses, one
// pipeline run), element 0 equal to `out`. Any other value is
// InvalidArgumentError before the mesh is read.
//
// `descriptor` is DescribeRequest.descriptor_kind (descriptor_kind.h;
// empty: the hybrid). An unknown name, or poses > 1 with a kind without
// poses, is InvalidArgumentError before the mesh is read. A kind other than
// the hybrid reads only params.align (unset: defaults.align).
absl::Status DescribeInto(
    Describer& describer, const v1::MeshData& mesh,
    const v1::DescriptorParams& params, uint32_t poses,
    std::string_view descriptor, const DescriptorParams& defaults,
    const MeshLimits& limits, v1::Descriptor* out,
    google::protobuf::RepeatedPtrField<v1::Descriptor>* poses_out,
    ExtractorMetrics* metrics = nullptr);

absl::Status RenderInto(Describer& describer,
                        const v1::RenderViewsRequest& request,
                        const DescriptorParams& defaults,
                        const MeshLimits& limits, v1::RenderViewsResponse* out,
                        ExtractorMetrics* metrics = nullptr);

// RenderThumbnail: the size checked (0: the default) before the mesh is read,
// then the mesh read under `limits` and drawn (thumbnail.h).
absl::Status ThumbnailInto(const v1::RenderThumbnailRequest& request,
                           const MeshLimits& limits,
                           v1::RenderThumbnailResponse* out,
                           ExtractorMetrics* metrics = nullptr);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIBE_REQUEST_H_
