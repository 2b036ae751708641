#include "clients/radish/common_flags.h"

#include <chrono>

#include "absl/flags/flag.h"

ABSL_FLAG(std::string, extractor, "127.0.0.1:50051",
          "radish-extractor address");
ABSL_FLAG(std::string, index, "127.0.0.1:50052", "radish-index address");
ABSL_FLAG(bool, json, false, "machine-readable output: one JSON object a line");
ABSL_FLAG(int, deadline_s, 60, "deadline of each call, in seconds");
ABSL_FLAG(std::string, align, "",
          "descriptor alignment: none, pca or cpca (default: the server's)");
ABSL_FLAG(std::string, out, "",
          "where results go: render: a folder for the PNG files; eval: a "
          "results JSON file; plot: the SVG file");
ABSL_FLAG(int, width, 0, "rendered view width W (default: the server's, 256)");

namespace radish::cli {

absl::StatusOr<v1::DescriptorParams> ParamsFromFlags() {
  v1::DescriptorParams p;
  const std::string align = absl::GetFlag(FLAGS_align);
  if (align == "none") {
    p.set_align(v1::ALIGNMENT_NONE);
  } else if (align == "pca") {
    p.set_align(v1::ALIGNMENT_PCA);
  } else if (align == "cpca") {
    p.set_align(v1::ALIGNMENT_CPCA);
  } else if (!align.empty()) {
    return absl::InvalidArgumentError("--align must be none, pca or cpca");
  }
  if (absl::GetFlag(FLAGS_width) < 0) {
    return absl::InvalidArgumentError("--width must be positive");
  }
  p.set_image_size(absl::GetFlag(FLAGS_width));
  return p;
}

ExtractorClient MakeExtractorClient() {
  return ExtractorClient(absl::GetFlag(FLAGS_extractor),
                         std::chrono::seconds(absl::GetFlag(FLAGS_deadline_s)));
}

IndexClient MakeIndexClient() {
  return IndexClient(absl::GetFlag(FLAGS_index), CallDeadline());
}

std::chrono::milliseconds CallDeadline() {
  return std::chrono::seconds(absl::GetFlag(FLAGS_deadline_s));
}

}  // namespace radish::cli
