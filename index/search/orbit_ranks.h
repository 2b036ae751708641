// Orbit ranks: a row kept as its pose-invariant key (pose_group.h) and, for
// each value an orbit of two or more coordinates holds, its rank among that
// orbit's values (one byte), which give the row back exactly:
//
//   row[c] = key[orbit[rank[c]]]  for c in an orbit (ascending coordinates),
//   row[c] = key[c]               for a coordinate no pose moves.
//
// A keyed RowTable (row_table.h) stores these instead of the row beside its
// key: 4 dim + moving_count() bytes a row rather than 8 dim.
//
// Equal values within an orbit are ranked in coordinate order (a stable
// sort), and the key is written from the row's own values in rank order, so
// the row comes back bit for bit (zeros keep their sign) and the key equals
// PoseGroup::Key's up to the order of values that compare equal (+0, -0).
#ifndef RADISH_INDEX_SEARCH_ORBIT_RANKS_H_
#define RADISH_INDEX_SEARCH_ORBIT_RANKS_H_

#include <cstddef>
#include <cstdint>

#include "index/search/pose_group.h"

namespace radish::index {

// Ranks are one byte: orbits of at most this many coordinates.
inline constexpr size_t kMaxRankedOrbit = 256;

// Whether `group`'s rows can be kept as key and ranks.
inline bool RanksFit(const PoseGroup& group) {
  return group.largest_orbit() <= kMaxRankedOrbit;
}

// The key of `row` into `key` (group.dim() floats) and its ranks into
// `ranks` (group.moving_count() bytes, orbit by orbit as group.orbit()
// lists them). RanksFit(group) only.
void EncodeRow(const PoseGroup& group, const float* row, float* key,
               uint8_t* ranks);

// The row EncodeRow was given, bit for bit, into `row` (group.dim() floats;
// not `key`).
void DecodeRow(const PoseGroup& group, const float* key, const uint8_t* ranks,
               float* row);

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_ORBIT_RANKS_H_
