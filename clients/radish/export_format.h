// The folder `radish export` writes and `radish import` reads
// (docs/operations.md "Export format"), plain enough for numpy:
//   manifest.json  {"format": "radish-export/1", "count": N, "g_size": G,
//                   "l_size": L, "record": the records' shared fields (a
//                   radish.v1.Descriptor without vectors or facts, as proto
//                   JSON), "profile": the index's profile}
//   items.jsonl    one JSON object a line, in id order: {"id", "metadata",
//                  "facts"}; line i is row i of both arrays
//   g.npy, l.npy   float32 arrays of shape (N, G) and (N, L), C order (NPY
//                  format 1.0): np.load("g.npy", mmap_mode="r")
#ifndef RADISH_CLIENTS_RADISH_EXPORT_FORMAT_H_
#define RADISH_CLIENTS_RADISH_EXPORT_FORMAT_H_

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace radish::cli {

inline constexpr char kExportFormat[] = "radish-export/1";

// Writes a float32 (rows, cols) NPY file a row at a time; the header, which
// holds the row count, is rewritten by Close.
class NpyWriter {
 public:
  static absl::StatusOr<NpyWriter> Open(const std::string& path, size_t cols);
  NpyWriter(NpyWriter&&) = default;

  // `values` has cols entries.
  absl::Status Append(const float* values);
  // Rewrites the header with the row count; the file is complete after it.
  absl::Status Close();
  uint64_t rows() const { return rows_; }

 private:
  NpyWriter(std::string path, size_t cols)
      : path_(std::move(path)), cols_(cols) {}
  absl::Status WriteHeader();

  std::string path_;
  size_t cols_;
  uint64_t rows_ = 0;
  std::ofstream out_;
};

// Reads a float32 C-order NPY file of shape (rows, cols) a row at a time.
class NpyReader {
 public:
  // InvalidArgument naming the file for anything but a 2-D little-endian
  // float32 C-order array of version 1.0 or 2.0, or a file shorter than its
  // header says.
  static absl::StatusOr<NpyReader> Open(const std::string& path);
  NpyReader(NpyReader&&) = default;

  uint64_t rows() const { return rows_; }
  size_t cols() const { return cols_; }
  // The next row; OutOfRange after the last.
  absl::Status Next(std::vector<float>* row);

 private:
  explicit NpyReader(std::string path) : path_(std::move(path)) {}

  std::string path_;
  uint64_t rows_ = 0;
  size_t cols_ = 0;
  uint64_t read_ = 0;
  std::ifstream in_;
};

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_EXPORT_FORMAT_H_
