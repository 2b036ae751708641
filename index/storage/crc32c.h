// CRC-32C (Castagnoli), the checksum of every log and snapshot record.
// SSE4.2's crc32 instruction when the CPU has it, a table otherwise; both give
// the same values.
#ifndef RADISH_INDEX_STORAGE_CRC32C_H_
#define RADISH_INDEX_STORAGE_CRC32C_H_

#include <cstdint>

#include "absl/strings/string_view.h"

namespace radish::index::crc32c {

// CRC of `data` continuing from `crc` (0 to start).
uint32_t Extend(uint32_t crc, absl::string_view data);
inline uint32_t Value(absl::string_view data) { return Extend(0, data); }

// Stored CRCs are masked (as leveldb does) so that a CRC of bytes that
// themselves contain CRCs is not trivially related to them.
inline uint32_t Mask(uint32_t crc) {
  return ((crc >> 15) | (crc << 17)) + 0xa282ead8u;
}
inline uint32_t Unmask(uint32_t masked) {
  uint32_t rot = masked - 0xa282ead8u;
  return (rot >> 17) | (rot << 15);
}

}  // namespace radish::index::crc32c

#endif  // RADISH_INDEX_STORAGE_CRC32C_H_
