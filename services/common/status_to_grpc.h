// absl::Status <-> grpc::Status. The codes share their numbering, so the
// mapping is exact; the message travels unchanged.
#ifndef RADISH_SERVICES_COMMON_STATUS_TO_GRPC_H_
#define RADISH_SERVICES_COMMON_STATUS_TO_GRPC_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace radish {

grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_STATUS_TO_GRPC_H_
