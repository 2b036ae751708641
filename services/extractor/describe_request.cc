#include "services/extractor/describe_request.h"

#include <chrono>
#include <span>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/common/descriptor_convert.h"
#include "services/extractor/descriptor/descriptor_kind.h"
#include "services/extractor/descriptor/record/poses.h"
#include "services/extractor/descriptor/record/views.h"
#include "services/extractor/descriptor/render/png_encode.h"
#include "services/extractor/descriptor/render/thumbnail.h"

namespace radish {

absl::Status CheckCallAlive(grpc::CallbackServerContext* context) {
  if (context->IsCancelled()) {
    return absl::CancelledError("the client cancelled the call");
  }
  if (context->deadline() < std::chrono::system_clock::now()) {
    return absl::DeadlineExceededError(
        "the call's deadline passed while the mesh waited for a render worker");
  }
  return absl::OkStatus();
}

absl::StatusOr<Mesh> ReadRequestMesh(const v1::MeshData& data,
                                     const MeshLimits& limits) {
  ReadOptions options;
  options.format_hint = data.format_hint();
  options.filename = data.filename();
  options.limits = limits;
  return ReadMesh(data.data(), options);
}

namespace {

// ReadRequestMesh, timed into `metrics` when it succeeds.
absl::StatusOr<Mesh> ReadObserved(const v1::MeshData& data,
                                  const MeshLimits& limits,
                                  ExtractorMetrics* metrics) {
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<Mesh> mesh = ReadRequestMesh(data, limits);
  if (mesh.ok() && metrics != nullptr) {
    metrics->ObserveRead(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count(),
        mesh->triangles.size());
  }
  return mesh;
}

// The defaults with the request's alignment alone: what a kind that reads
// at most `align` gets, whatever else the request (or a client profile)
// set for the hybrid.
absl::StatusOr<DescriptorParams> AlignmentOnlyParams(
    const v1::DescriptorParams& proto, const DescriptorParams& defaults) {
  v1::DescriptorParams align_only;
  align_only.set_align(proto.align());
  DescriptorParams base;
  base.align = defaults.align;
  return ParamsFromProto(align_only, base);
}

}  // namespace

absl::Status DescribeInto(
    Describer& describer, const v1::MeshData& mesh_data,
    const v1::DescriptorParams& params_proto, uint32_t poses,
    std::string_view descriptor, const DescriptorParams& defaults,
    const MeshLimits& limits, v1::Descriptor* out,
    google::protobuf::RepeatedPtrField<v1::Descriptor>* poses_out,
    ExtractorMetrics* metrics) {
  if (poses != 0 && poses != 1 && poses != 24 && poses != 48) {
    return absl::InvalidArgumentError(
        absl::StrCat("poses must be 0, 1, 24 or 48, not ", poses));
  }
  absl::StatusOr<const DescriptorKind*> kind = DescriptorKindNamed(descriptor);
  if (!kind.ok()) return kind.status();
  if (poses > 1 && !(*kind)->supports_poses()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the ", std::string((*kind)->name()),
                     " descriptor has no pose variants; poses must be 0 or 1, "
                     "not ",
                     poses));
  }
  absl::StatusOr<DescriptorParams> params =
      (*kind)->reads() == "all" ? ParamsFromProto(params_proto, defaults)
                                : AlignmentOnlyParams(params_proto, defaults);
  if (!params.ok()) return params.status();
  absl::StatusOr<Mesh> mesh = ReadObserved(mesh_data, limits, metrics);
  if (!mesh.ok()) return mesh.status();
  StageTimes times;
  if (poses <= 1) {
    absl::StatusOr<Descriptor> d =
        (*kind)->Describe(describer, *std::move(mesh), *params, &times);
    if (!d.ok()) return d.status();
    // The stage histograms are the hybrid pipeline's.
    if (metrics != nullptr && (*kind)->has_local()) {
      metrics->ObserveStages(times);
    }
    DescriptorToProto(*d, out);
    return absl::OkStatus();
  }
  absl::StatusOr<std::vector<Descriptor>> posed = describer.DescribePoses(
      *std::move(mesh), *params, static_cast<int>(poses),
      PoseMethod::kPermutedViews, &times);
  if (!posed.ok()) return posed.status();
  if (metrics != nullptr) metrics->ObserveStages(times);
  DescriptorToProto(posed->front(), out);
  poses_out->Reserve(static_cast<int>(posed->size()));
  for (const Descriptor& d : *posed) DescriptorToProto(d, poses_out->Add());
  return absl::OkStatus();
}

absl::Status RenderInto(Describer& describer,
                        const v1::RenderViewsRequest& request,
                        const DescriptorParams& defaults,
                        const MeshLimits& limits, v1::RenderViewsResponse* out,
                        ExtractorMetrics* metrics) {
  absl::StatusOr<DescriptorParams> params =
      ParamsFromProto(request.params(), defaults);
  if (!params.ok()) return params.status();
  absl::StatusOr<Mesh> mesh = ReadObserved(request.mesh(), limits, metrics);
  if (!mesh.ok()) return mesh.status();
  absl::StatusOr<RenderedViews> views =
      describer.RenderViews(*std::move(mesh), *params);
  if (!views.ok()) return views.status();
  ParamsToProto(*params, out->mutable_params());
  const size_t pixels = static_cast<size_t>(views->width) * views->width;
  for (int i = 0; i < kViewCount; ++i) {
    absl::StatusOr<std::string> png = EncodeGrayPng(
        std::span<const float>(views->pixels).subspan(i * pixels, pixels),
        views->width);
    if (!png.ok()) return png.status();
    v1::RenderedView* v = out->add_views();
    v->set_index(i);
    v->set_name(ViewName(i));
    const Vec3& dir = StandardViews()[i].direction;
    v->set_direction_x(static_cast<float>(dir.x));
    v->set_direction_y(static_cast<float>(dir.y));
    v->set_direction_z(static_cast<float>(dir.z));
    v->set_png(*std::move(png));
  }
  return absl::OkStatus();
}

absl::Status ThumbnailInto(const v1::RenderThumbnailRequest& request,
                           const MeshLimits& limits,
                           v1::RenderThumbnailResponse* out,
                           ExtractorMetrics* metrics) {
  ThumbnailOptions options;
  if (request.size() != 0) {
    if (request.size() < static_cast<uint32_t>(kMinThumbnailSize) ||
        request.size() > static_cast<uint32_t>(kMaxThumbnailSize)) {
      return absl::InvalidArgumentError(
          absl::StrCat("thumbnail size must be in [", kMinThumbnailSize, ", ",
                       kMaxThumbnailSize, "] (0: ", kDefaultThumbnailSize,
                       "), not ", request.size()));
    }
    options.size = static_cast<int>(request.size());
  }
  absl::StatusOr<Mesh> mesh = ReadObserved(request.mesh(), limits, metrics);
  if (!mesh.ok()) return mesh.status();
  absl::StatusOr<std::string> png =
      RenderThumbnailPng(*std::move(mesh), options);
  if (!png.ok()) return png.status();
  out->set_png(*std::move(png));
  out->set_width(static_cast<uint32_t>(options.size));
  out->set_height(static_cast<uint32_t>(options.size));
  return absl::OkStatus();
}

}  // namespace radish
