#include "services/common/status_to_grpc.h"

#include <iterator>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "radish/v1/error_reason.pb.h"

namespace radish {
namespace {

using index::ErrorReason;

// The library's numbers are the wire's.
static_assert(static_cast<int>(ErrorReason::kUnspecified) ==
              v1::REASON_UNSPECIFIED);
static_assert(static_cast<int>(ErrorReason::kIdentityMismatch) ==
              v1::IDENTITY_MISMATCH);
static_assert(static_cast<int>(ErrorReason::kValueOutOfRange) ==
              v1::VALUE_OUT_OF_RANGE);
static_assert(static_cast<int>(ErrorReason::kInvalidId) == v1::INVALID_ID);
static_assert(static_cast<int>(ErrorReason::kDuplicateId) == v1::DUPLICATE_ID);
static_assert(std::size(index::kErrorReasons) == v1::ErrorReason_MAX,
              "every wire reason is the library's");

v1::ErrorReason ErrorReasonToProto(ErrorReason reason) {
  return static_cast<v1::ErrorReason>(reason);
}

// A value this build does not know (a newer server's) is no reason.
ErrorReason ErrorReasonFromProto(int reason) {
  for (ErrorReason r : index::kErrorReasons) {
    if (static_cast<int>(r) == reason) return r;
  }
  return ErrorReason::kUnspecified;
}

}  // namespace

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const auto code = static_cast<grpc::StatusCode>(status.code());
  std::string message(status.message());
  const ErrorReason reason = index::ErrorReasonOf(status);
  if (reason == ErrorReason::kUnspecified) return grpc::Status(code, message);
  v1::ErrorDetail detail;
  detail.set_reason(ErrorReasonToProto(reason));
  v1::RpcStatus details;
  details.set_code(static_cast<int>(code));
  details.add_details()->PackFrom(detail);
  return grpc::Status(code, std::move(message), details.SerializeAsString());
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  absl::Status out(static_cast<absl::StatusCode>(status.error_code()),
                   status.error_message());
  v1::RpcStatus details;
  if (status.error_details().empty() ||
      !details.ParseFromString(status.error_details())) {
    return out;
  }
  for (const google::protobuf::Any& any : details.details()) {
    v1::ErrorDetail detail;
    if (any.UnpackTo(&detail)) {
      return index::WithErrorReason(ErrorReasonFromProto(detail.reason()),
                                    std::move(out));
    }
  }
  return out;
}

void ToItemError(const absl::Status& status, v1::ItemError* error) {
  error->set_code(static_cast<int>(status.code()));
  error->set_message(std::string(status.message()));
  error->set_reason(ErrorReasonToProto(index::ErrorReasonOf(status)));
}

absl::Status FromItemError(const v1::ItemError& error) {
  if (error.code() == 0) return absl::OkStatus();
  return index::WithErrorReason(
      ErrorReasonFromProto(error.reason()),
      absl::Status(static_cast<absl::StatusCode>(error.code()),
                   error.message()));
}

ErrorReason ErrorReasonOf(const v1::ItemError& error) {
  return ErrorReasonFromProto(error.reason());
}

grpc::Status StreamEndStatus(bool cancelled, bool over_limit,
                             int64_t max_stream_items) {
  if (cancelled) {
    return grpc::Status(grpc::StatusCode::CANCELLED,
                        "the client cancelled the stream");
  }
  if (over_limit) {
    return ToGrpcStatus(absl::ResourceExhaustedError(absl::StrCat(
        "stream item ", max_stream_items + 1, " exceeds --max_stream_items ",
        max_stream_items, "; the earlier ones were answered")));
  }
  return grpc::Status::OK;
}

}  // namespace radish
