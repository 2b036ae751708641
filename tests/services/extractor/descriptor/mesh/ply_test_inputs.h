// PLY inputs the PLY reader tests share: binary bodies written value by
// value in either byte order, and the header of a small tetrahedron.
#ifndef RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_TEST_INPUTS_H_
#define RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_TEST_INPUTS_H_

#include <algorithm>
#include <cstring>
#include <string>

namespace radish::testing {

// Appends values in a byte order, for binary PLY bodies written by hand.
class PlyBytes {
 public:
  explicit PlyBytes(bool big_endian, std::string head = "")
      : big_endian_(big_endian), bytes_(std::move(head)) {}
  template <typename T>
  PlyBytes& Add(T value) {
    char buf[sizeof(T)];
    std::memcpy(buf, &value, sizeof(T));
    if (big_endian_) std::reverse(buf, buf + sizeof(T));
    bytes_.append(buf, sizeof(T));
    return *this;
  }
  template <typename T, typename... More>
  PlyBytes& Add(T value, More... more) {
    Add(value);
    return Add(more...);
  }
  const std::string& str() const { return bytes_; }

 private:
  bool big_endian_;
  std::string bytes_;
};

// A tetrahedron's four vertices, for hand-written bodies.
inline constexpr double kTetrahedron[4][3] = {
    {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

// "ply", the format line and `rest` (elements, properties) up to end_header.
inline std::string PlyHead(const std::string& format, const std::string& rest) {
  return "ply\nformat " + format + " 1.0\n" + rest + "end_header\n";
}

inline const char* kXyzFloat =
    "property float x\nproperty float y\nproperty float z\n";

}  // namespace radish::testing

#endif  // RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_TEST_INPUTS_H_
