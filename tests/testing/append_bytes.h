// The bytes of a value appended to a string as they lie in memory (little
// endian on every machine radish builds for): how the test writers build
// binary files (STL, PLY, 3DS, zip).
#ifndef RADISH_TESTS_TESTING_APPEND_BYTES_H_
#define RADISH_TESTS_TESTING_APPEND_BYTES_H_

#include <cstring>
#include <string>
#include <type_traits>

namespace radish::testing {

template <typename T>
inline void Append(std::string& out, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));
  out.append(buf, sizeof(T));
}

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_APPEND_BYTES_H_
