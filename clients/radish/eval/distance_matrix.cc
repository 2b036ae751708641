#include "clients/radish/eval/distance_matrix.h"

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "clients/radish/eval/cla.h"

namespace radish::eval {

absl::StatusOr<DistanceMatrix> DistanceMatrix::FromValues(
    size_t n, std::vector<float> values) {
  if (values.size() != n * n) {
    return absl::InvalidArgumentError(
        absl::StrCat("a ", n, " × ", n, " matrix needs ", n * n,
                     " values, got ", values.size()));
  }
  DistanceMatrix m;
  m.n_ = n;
  m.values_ = std::move(values);
  return m;
}

absl::StatusOr<DistanceMatrix> DecodeDistanceMatrix(absl::string_view bytes,
                                                    size_t n,
                                                    absl::string_view source) {
  const size_t want = n * n * sizeof(float);
  if (bytes.size() != want) {
    std::string hint;
    if (bytes.size() % 4 == 0) {
      const size_t floats = bytes.size() / 4;
      const auto side = static_cast<size_t>(
          std::llround(std::sqrt(static_cast<double>(floats))));
      if (side * side == floats)
        hint = absl::StrCat(" (it would fit ", side, " models)");
    }
    return absl::InvalidArgumentError(
        absl::StrCat(source, " is ", bytes.size(), " bytes; ", n,
                     " models need ", n, " × ", n, " × 4 = ", want, hint));
  }
  std::vector<float> values(n * n);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  for (size_t i = 0; i < values.size(); ++i, p += 4) {
    const uint32_t u = uint32_t{p[0]} | uint32_t{p[1]} << 8 |
                       uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
    values[i] = std::bit_cast<float>(u);
  }
  return DistanceMatrix::FromValues(n, std::move(values));
}

std::string EncodeDistanceMatrix(const DistanceMatrix& m) {
  std::string bytes(m.values().size() * 4, '\0');
  for (size_t i = 0; i < m.values().size(); ++i) {
    const auto u = std::bit_cast<uint32_t>(m.values()[i]);
    for (int b = 0; b < 4; ++b)
      bytes[4 * i + b] = static_cast<char>((u >> (8 * b)) & 0xff);
  }
  return bytes;
}

absl::StatusOr<DistanceMatrix> ReadDistanceMatrixFile(const std::string& path,
                                                      size_t n) {
  absl::StatusOr<std::string> bytes = ReadWholeFile(path);
  if (!bytes.ok()) return bytes.status();
  return DecodeDistanceMatrix(*bytes, n, path);
}

absl::Status WriteDistanceMatrixFile(const DistanceMatrix& m,
                                     const std::string& path) {
  const std::string bytes = EncodeDistanceMatrix(m);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot create ", path, ": ", std::strerror(errno)));
  }
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return absl::DataLossError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

}  // namespace radish::eval
