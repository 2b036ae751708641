// Helpers the mesh reader tests share: read options naming a file, and a
// capture of what spdlog's default logger says (for tests of a warning).
#ifndef RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_MESH_TEST_UTIL_H_
#define RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_MESH_TEST_UTIL_H_

#include <memory>
#include <sstream>
#include <string>
#include <utility>

#include "services/extractor/descriptor/mesh/reader.h"
#include "spdlog/sinks/ostream_sink.h"
#include "spdlog/spdlog.h"

namespace radish::testing {

// Options whose file name (and so its extension) picks the reader.
inline ReadOptions Named(std::string filename) {
  ReadOptions o;
  o.filename = std::move(filename);
  return o;
}

// Collects what spdlog's default logger says while it lives.
class CapturedLog {
 public:
  CapturedLog()
      : previous_(spdlog::default_logger()),
        sink_(std::make_shared<spdlog::sinks::ostream_sink_mt>(out_)) {
    auto logger = std::make_shared<spdlog::logger>("capture", sink_);
    logger->set_pattern("%l %v");
    spdlog::set_default_logger(logger);
  }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  ~CapturedLog() { spdlog::set_default_logger(previous_); }

  std::string text() const { return out_.str(); }
  // Occurrences of `part` in what was logged.
  int Count(const std::string& part) const {
    const std::string all = out_.str();
    int n = 0;
    for (size_t p = all.find(part); p != std::string::npos;
         p = all.find(part, p + 1)) {
      ++n;
    }
    return n;
  }

 private:
  std::shared_ptr<spdlog::logger> previous_;
  std::ostringstream out_;
  std::shared_ptr<spdlog::sinks::ostream_sink_mt> sink_;
};

}  // namespace radish::testing

#endif  // RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_MESH_TEST_UTIL_H_
