#include "index/search/orbit_ranks.h"

#include <cstring>

namespace radish::index {

void EncodeRow(const PoseGroup& group, const float* row, float* key,
               uint8_t* ranks) {
  std::memcpy(key, row, group.dim() * sizeof(float));
  // order[r]: the orbit member (an index into its coordinates) of rank r.
  uint16_t order[kMaxRankedOrbit];
  for (size_t o = 0; o < group.orbit_count(); ++o) {
    const absl::Span<const uint32_t> coords = group.orbit(o);
    const size_t n = coords.size();
    // Insertion sort: stable, and well defined for any floats (orbits are
    // small).
    for (size_t i = 0; i < n; ++i) {
      const float v = row[coords[i]];
      size_t j = i;
      for (; j > 0 && v < row[coords[order[j - 1]]]; --j) {
        order[j] = order[j - 1];
      }
      order[j] = static_cast<uint16_t>(i);
    }
    for (size_t r = 0; r < n; ++r) {
      key[coords[r]] = row[coords[order[r]]];
      ranks[order[r]] = static_cast<uint8_t>(r);
    }
    ranks += n;
  }
}

void DecodeRow(const PoseGroup& group, const float* key, const uint8_t* ranks,
               float* row) {
  std::memcpy(row, key, group.dim() * sizeof(float));
  for (size_t o = 0; o < group.orbit_count(); ++o) {
    const absl::Span<const uint32_t> coords = group.orbit(o);
    for (size_t i = 0; i < coords.size(); ++i) {
      row[coords[i]] = key[coords[ranks[i]]];
    }
    ranks += coords.size();
  }
}

}  // namespace radish::index
