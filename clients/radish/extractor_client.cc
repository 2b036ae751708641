#include "clients/radish/extractor_client.h"

#include <grpcpp/grpcpp.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/rpc_channel.h"
#include "services/common/status_to_grpc.h"

namespace radish::cli {

absl::StatusOr<std::string> ReadFileBytes(const std::string& path,
                                          uint64_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: %.1f MiB (%d bytes), over the %.1f MiB the extractor accepts "
        "(radish-extractor --max_mesh_bytes, 256 MiB by default); for an "
        "extractor started with a larger limit, pass the same --max_mesh_bytes "
        "here",
        path, size / 1048576.0, size, max_bytes / 1048576.0));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return absl::PermissionDeniedError(absl::StrCat(path, ": cannot open"));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

absl::StatusOr<std::string> ExtractorClient::ReadMesh(
    const std::string& path) const {
  return ReadFileBytes(path, max_mesh_bytes_);
}

ExtractorClient::ExtractorClient(std::string address,
                                 std::chrono::milliseconds deadline,
                                 const ChannelSecurity& security)
    : address_(std::move(address)), deadline_(deadline) {
  // Meshes may be large; descriptors and PNGs are small.
  stub_ = v1::Extractor::NewStub(
      MakeChannel(address_, 512 << 20, 64 << 20, security));
}

absl::Status ExtractorClient::Explain(const grpc::Status& status) const {
  return ExplainRpcError(status, "radish-extractor", address_, "extractor");
}

// Both calls send a mesh file and parameters; only the RPC differs.
template <typename Request, typename Response, typename Rpc>
absl::StatusOr<Response> ExtractorClient::CallWithFile(
    const std::string& path, const v1::DescriptorParams& params, Rpc rpc,
    const std::function<void(Request*)>& fill) {
  absl::StatusOr<std::string> bytes = ReadMesh(path);
  if (!bytes.ok()) return bytes.status();
  Request request;
  request.mutable_mesh()->set_data(*std::move(bytes));
  request.mutable_mesh()->set_filename(std::filesystem::path(path).filename());
  *request.mutable_params() = params;
  if (fill) fill(&request);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + deadline_);
  Response response;
  grpc::Status s = (stub_.get()->*rpc)(&ctx, request, &response);
  if (!s.ok()) return Explain(s);
  return response;
}

absl::StatusOr<v1::Descriptor> ExtractorClient::DescribeFile(
    const std::string& path, const v1::DescriptorParams& params) {
  absl::StatusOr<v1::DescribeResponse> r =
      CallWithFile<v1::DescribeRequest, v1::DescribeResponse>(
          path, params, &v1::Extractor::Stub::Describe,
          [this](v1::DescribeRequest* request) {
            request->set_descriptor_kind(descriptor_kind_);
          });
  if (!r.ok()) return r.status();
  return r->record();
}

absl::StatusOr<v1::DescribeResponse> ExtractorClient::DescribeFilePoses(
    const std::string& path, const v1::DescriptorParams& params,
    uint32_t poses) {
  return CallWithFile<v1::DescribeRequest, v1::DescribeResponse>(
      path, params, &v1::Extractor::Stub::Describe,
      [this, poses](v1::DescribeRequest* request) {
        request->set_poses(poses);
        request->set_descriptor_kind(descriptor_kind_);
      });
}

absl::StatusOr<v1::RenderViewsResponse> ExtractorClient::RenderFile(
    const std::string& path, const v1::DescriptorParams& params) {
  return CallWithFile<v1::RenderViewsRequest, v1::RenderViewsResponse>(
      path, params, &v1::Extractor::Stub::RenderViews);
}

absl::StatusOr<std::string> ExtractorClient::ThumbnailPng(
    const std::string& path, uint32_t size) {
  absl::StatusOr<std::string> bytes = ReadMesh(path);
  if (!bytes.ok()) return bytes.status();
  v1::RenderThumbnailRequest request;
  request.mutable_mesh()->set_data(*std::move(bytes));
  request.mutable_mesh()->set_filename(std::filesystem::path(path).filename());
  request.set_size(size);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + deadline_);
  v1::RenderThumbnailResponse response;
  grpc::Status s = stub_->RenderThumbnail(&ctx, request, &response);
  if (!s.ok()) return Explain(s);
  return std::move(*response.mutable_png());
}

std::unique_ptr<ExtractorClient::DescribeStream>
ExtractorClient::OpenDescribeStream(std::chrono::milliseconds deadline) {
  return std::make_unique<DescribeStream>(
      deadline,
      [this](grpc::ClientContext* ctx) { return stub_->DescribeStream(ctx); },
      [this](const grpc::Status& s) { return Explain(s); });
}

}  // namespace radish::cli
