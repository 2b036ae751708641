// PoseGroup: the poses a record can be compared in, as permutations of its
// values (IndexOptions::pose_permutations), and a pose-invariant key of a
// row that bounds every posed distance from below.
//
// The key. The permutations split the coordinates into orbits (i and
// perm[i] are in one orbit for every permutation); a pose only moves values
// within an orbit. The key of a row holds each orbit's values sorted
// ascending, at the orbit's own positions (so G's stay in G, L's in L). For
// any rows a, b and any pose p, matching sorted values is the cheapest
// matching of an orbit's values in L1 and in L2, hence
//
//   |key(a) - key(b)|_c  <=  min_p |a - p(b)|_c   for each component c,
//
// and any non-negative mix of the components (the hybrid distance under any
// normalisers) is bounded the same way. The key is invariant under the
// group, so one proposal in key space serves every pose (the pre-filter
// indexes keys), and the bound lets exact ranking skip most rows
// (pose_rank.h). Nor does the key cost a second copy of the rows: the key
// and each moving value's rank within its orbit (orbit_ranks.h, a byte)
// give the row back exactly, so a keyed RowTable keeps those instead.
//
// Immutable after Create; thread-safe.
#ifndef RADISH_INDEX_SEARCH_POSE_GROUP_H_
#define RADISH_INDEX_SEARCH_POSE_GROUP_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"

namespace radish::index {

// posed[i] = row[permutation[i]], G's values first, then L's.
using Permutation = std::vector<uint32_t>;

class PoseGroup {
 public:
  // A contiguous range of coordinates [begin, begin + size) in one
  // component.
  struct Run {
    uint32_t begin;
    uint32_t size;
    bool local;  // in L (else G)
  };

  // At least two permutations of [0, g_size + l_size), each keeping G's
  // coordinates in G; InvalidArgument otherwise.
  static absl::StatusOr<std::shared_ptr<const PoseGroup>> Create(
      std::vector<Permutation> permutations, size_t g_size, size_t l_size);

  size_t size() const { return permutations_.size(); }
  size_t dim() const { return g_size_ + l_size_; }
  size_t g_size() const { return g_size_; }
  const Permutation& permutation(size_t p) const { return permutations_[p]; }

  // Every row of `rows` in every pose (row-major, then pose), into
  // `storage`; `out` points at the posed rows.
  void Expand(absl::Span<const float* const> rows, std::vector<float>& storage,
              std::vector<const float*>& out) const;

  // The key of `row` (file comment) into `key` (dim() floats).
  void Key(const float* row, float* key) const;

  // The orbits of two or more coordinates (file comment), each ascending.
  size_t orbit_count() const { return orbit_begin_.size() - 1; }
  absl::Span<const uint32_t> orbit(size_t o) const {
    return absl::MakeConstSpan(orbit_coords_.data() + orbit_begin_[o],
                               orbit_begin_[o + 1] - orbit_begin_[o]);
  }
  // How many coordinates those orbits hold, and the largest one's size.
  size_t moving_count() const { return orbit_coords_.size(); }
  size_t largest_orbit() const { return largest_orbit_; }

  // Coordinates no pose moves (orbits of one), as runs: their distance is
  // the same in every pose.
  const std::vector<Run>& fixed() const { return fixed_; }
  // The other coordinates, as runs of at most kRunFloats floats.
  const std::vector<Run>& moving() const { return moving_; }
  static constexpr uint32_t kRunFloats = 64;

 private:
  PoseGroup() = default;

  std::vector<Permutation> permutations_;
  size_t g_size_ = 0;
  size_t l_size_ = 0;
  // Orbits of two or more coordinates: orbit o is
  // orbit_coords_[orbit_begin_[o] .. orbit_begin_[o + 1]), ascending.
  std::vector<uint32_t> orbit_coords_;
  std::vector<uint32_t> orbit_begin_;
  size_t largest_orbit_ = 0;
  std::vector<Run> fixed_;
  std::vector<Run> moving_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_POSE_GROUP_H_
