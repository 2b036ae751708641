// Calls the standard gRPC health service (grpc.health.v1.Health/Check)
// through a generic stub, so tests need no generated health protos.
#ifndef RADISH_TESTS_TESTING_GRPC_HEALTH_H_
#define RADISH_TESTS_TESTING_GRPC_HEALTH_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>

#include "absl/status/statusor.h"

namespace radish::testing {

// The serving status of the whole server (service ""): 1 = SERVING,
// 2 = NOT_SERVING; an error when the call fails.
absl::StatusOr<int> HealthCheck(
    const std::shared_ptr<grpc::Channel>& channel,
    std::chrono::milliseconds timeout = std::chrono::seconds(5));

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_GRPC_HEALTH_H_
