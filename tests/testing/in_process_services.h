// radish-extractor and radish-index served in process on free loopback
// ports, for tests that run CLI commands (commands.h) against the real
// services: the extractor on the CPU rasteriser with 2 workers, the index in
// a data folder of the caller's. Start() once; the destructor stops both.
#ifndef RADISH_TESTS_TESTING_IN_PROCESS_SERVICES_H_
#define RADISH_TESTS_TESTING_IN_PROCESS_SERVICES_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "index/index.h"
#include "services/extractor/describer_pool.h"
#include "services/extractor/extractor_service.h"
#include "services/index/index_service.h"

namespace radish::testing {

class InProcessServices {
 public:
  InProcessServices() = default;
  InProcessServices(const InProcessServices&) = delete;
  InProcessServices& operator=(const InProcessServices&) = delete;
  ~InProcessServices();

  // The index keeps its files in `data_dir` (made if missing). Errors: the
  // pool's, the index's, or UnavailableError when a server cannot listen.
  absl::Status Start(const std::string& data_dir);

  const std::string& extractor_address() const { return extractor_address_; }
  const std::string& index_address() const { return index_address_; }
  // The index the service serves, for tests that look behind it (after
  // Start).
  index::Index& index() { return *index_; }

 private:
  std::unique_ptr<DescriberPool> pool_;
  std::unique_ptr<ExtractorService> extractor_service_;
  std::unique_ptr<grpc::Server> extractor_server_;
  std::string extractor_address_;
  std::unique_ptr<index::Index> index_;
  std::unique_ptr<IndexService> index_service_;
  std::unique_ptr<grpc::Server> index_server_;
  std::string index_address_;
};

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_IN_PROCESS_SERVICES_H_
