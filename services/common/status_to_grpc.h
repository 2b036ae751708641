// absl::Status <-> grpc::Status and ItemError. The codes share their
// numbering, so the mapping is exact; the message travels unchanged, and the
// error reason (index/error_reason.h) travels as radish.v1.ErrorReason: in a
// call status's error details (a radish.v1.RpcStatus, google.rpc.Status's
// layout, holding a radish.v1.ErrorDetail) or in ItemError.reason. Clients
// act on the reason, never on the message.
#ifndef RADISH_SERVICES_COMMON_STATUS_TO_GRPC_H_
#define RADISH_SERVICES_COMMON_STATUS_TO_GRPC_H_

#include <grpcpp/support/status.h>

#include <cstdint>

#include "absl/status/status.h"
#include "index/error_reason.h"
#include "radish/v1/item_error.pb.h"

namespace radish {

// A reason is sent as error details; one without is a plain code + message.
grpc::Status ToGrpcStatus(const absl::Status& status);
// The reverse, for clients: the reason in the details (none, unparsable or
// unknown: none) comes back as the absl payload, which ErrorReasonOf reads.
absl::Status FromGrpcStatus(const grpc::Status& status);

// `status` (not OK) as one item's error: code, message and reason.
void ToItemError(const absl::Status& status, v1::ItemError* error);
// The reverse; an unset error (code 0) is OK.
absl::Status FromItemError(const v1::ItemError& error);
// What a client acts on: the reason of a call's status (FromGrpcStatus's) or
// of an item's error; kUnspecified for none and for values this build does
// not know (a newer server's). One name for both, for callers in radish.
inline index::ErrorReason ErrorReasonOf(const absl::Status& status) {
  return index::ErrorReasonOf(status);
}
index::ErrorReason ErrorReasonOf(const v1::ItemError& error);

// How a bidirectional stream ends once every answered item is written:
// CANCELLED if the client broke it off, RESOURCE_EXHAUSTED naming
// --max_stream_items if it sent more than that, else OK.
grpc::Status StreamEndStatus(bool cancelled, bool over_limit,
                             int64_t max_stream_items);

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_STATUS_TO_GRPC_H_
