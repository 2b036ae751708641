// A blocking client of radish-extractor for the CLI: one channel, deadlines
// on every call, errors that name the address and what to start.
#ifndef RADISH_CLIENTS_RADISH_EXTRACTOR_CLIENT_H_
#define RADISH_CLIENTS_RADISH_EXTRACTOR_CLIENT_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "absl/status/statusor.h"
#include "clients/radish/rpc_channel.h"
#include "radish/v1/extractor.grpc.pb.h"

namespace radish::cli {

// radish-extractor's default --max_mesh_bytes.
inline constexpr uint64_t kDefaultMaxMeshBytes = 256ull << 20;

class ExtractorClient {
 public:
  ExtractorClient(std::string address, std::chrono::milliseconds deadline,
                  const ChannelSecurity& security = {});

  // The descriptor kind every Describe call asks for (DescribeRequest.
  // descriptor_kind; empty: the hybrid). Stream requests are the caller's.
  void set_descriptor_kind(std::string kind) {
    descriptor_kind_ = std::move(kind);
  }
  const std::string& descriptor_kind() const { return descriptor_kind_; }

  // The largest mesh file sent (the extractor's --max_mesh_bytes, which the
  // client cannot ask for): a larger file is refused before it is read.
  void set_max_mesh_bytes(uint64_t bytes) { max_mesh_bytes_ = bytes; }
  // Reads a mesh file for sending (ReadFileBytes under max_mesh_bytes).
  absl::StatusOr<std::string> ReadMesh(const std::string& path) const;

  // Reads the file and sends it; the server's error (or a connection error
  // naming the address) otherwise.
  absl::StatusOr<v1::Descriptor> DescribeFile(
      const std::string& path, const v1::DescriptorParams& params);
  // DescribeFile asking for `poses` pose variants (DescribeRequest.poses:
  // 24 or 48 fill the response's poses, element 0 equal to its record).
  absl::StatusOr<v1::DescribeResponse> DescribeFilePoses(
      const std::string& path, const v1::DescriptorParams& params,
      uint32_t poses);
  absl::StatusOr<v1::RenderViewsResponse> RenderFile(
      const std::string& path, const v1::DescriptorParams& params);
  // A shaded thumbnail of the mesh file (RenderThumbnail): PNG bytes, 8-bit
  // RGB, `size` pixels a side (0: the extractor's default, 256; else
  // 16..1024). Errors: the file's (ReadMesh), or the server's naming the
  // mesh (INVALID_ARGUMENT for a mesh it cannot read), or a connection error.
  absl::StatusOr<std::string> ThumbnailPng(const std::string& path,
                                           uint32_t size = 0);

  // One DescribeStream call with its own deadline (ClientStream); each
  // response carries the request's tag and either the descriptor or that
  // item's error.
  using DescribeStream =
      ClientStream<v1::DescribeStreamRequest, v1::DescribeStreamResponse>;
  std::unique_ptr<DescribeStream> OpenDescribeStream(
      std::chrono::milliseconds deadline);

 private:
  absl::Status Explain(const grpc::Status& status) const;
  // `fill`, when given, sets the request's other fields.
  template <typename Request, typename Response, typename Rpc>
  absl::StatusOr<Response> CallWithFile(
      const std::string& path, const v1::DescriptorParams& params, Rpc rpc,
      const std::function<void(Request*)>& fill = nullptr);

  std::string address_;
  std::string descriptor_kind_;
  uint64_t max_mesh_bytes_ = kDefaultMaxMeshBytes;
  std::chrono::milliseconds deadline_;
  std::unique_ptr<v1::Extractor::Stub> stub_;
};

// Reads a whole file; NotFoundError / PermissionDeniedError naming the
// path, and InvalidArgumentError for a file over `max_bytes`, found from
// its size before anything is read.
absl::StatusOr<std::string> ReadFileBytes(const std::string& path,
                                          uint64_t max_bytes);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_EXTRACTOR_CLIENT_H_
