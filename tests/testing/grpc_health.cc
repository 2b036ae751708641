#include "tests/testing/grpc_health.h"

#include <grpcpp/generic/generic_stub.h>

#include <future>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace radish::testing {

absl::StatusOr<int> HealthCheck(const std::shared_ptr<grpc::Channel>& channel,
                                std::chrono::milliseconds timeout) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + timeout);
  // HealthCheckRequest{service: ""} serialises to zero bytes.
  grpc::Slice empty("", 0);
  grpc::ByteBuffer request(&empty, 1), response;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&ctx, "/grpc.health.v1.Health/Check", grpc::StubOptions(),
                 &request, &response,
                 [&done](grpc::Status s) { done.set_value(std::move(s)); });
  grpc::Status s = done.get_future().get();
  if (!s.ok()) {
    return absl::UnavailableError(
        absl::StrCat("health check failed: ", s.error_message()));
  }
  std::vector<grpc::Slice> slices;
  if (!response.Dump(&slices).ok()) return absl::InternalError("bad response");
  std::string bytes;
  for (const grpc::Slice& slice : slices)
    bytes.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  // HealthCheckResponse{status = 1}: field 1, varint -> 0x08 <status>.
  if (bytes.empty()) return 0;  // UNKNOWN is the default and encodes empty
  if (bytes.size() != 2 || bytes[0] != 0x08) {
    return absl::InternalError("unexpected health response encoding");
  }
  return static_cast<int>(bytes[1]);
}

}  // namespace radish::testing
