// In-process gRPC servers for tests: one service on a free loopback port.
#ifndef RADISH_TESTS_TESTING_LOOPBACK_SERVER_H_
#define RADISH_TESTS_TESTING_LOOPBACK_SERVER_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

namespace radish::testing {

// `service` served in process on a free loopback port, plaintext; its
// "127.0.0.1:PORT" in *address. Null if it could not start.
inline std::unique_ptr<grpc::Server> ServeOnLoopback(grpc::Service* service,
                                                     std::string* address) {
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                           &port);
  builder.RegisterService(service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  *address = "127.0.0.1:" + std::to_string(port);
  return server;
}

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_LOOPBACK_SERVER_H_
