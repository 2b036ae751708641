#include "index/search/pose_group.h"

#include <algorithm>
#include <cstring>
#include <numeric>

#include "absl/strings/str_cat.h"

namespace radish::index {
namespace {

uint32_t Root(std::vector<uint32_t>& parent, uint32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

// Appends [begin, end) of one component to `runs`, split into pieces of at
// most `max_size` floats.
void AppendRun(uint32_t begin, uint32_t end, bool local, uint32_t max_size,
               std::vector<PoseGroup::Run>& runs) {
  for (uint32_t b = begin; b < end; b += max_size) {
    runs.push_back({b, std::min(max_size, end - b), local});
  }
}

}  // namespace

absl::StatusOr<std::shared_ptr<const PoseGroup>> PoseGroup::Create(
    std::vector<Permutation> permutations, size_t g_size, size_t l_size) {
  const size_t dim = g_size + l_size;
  if (permutations.size() < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("a pose group needs at least two permutations, got ",
                     permutations.size()));
  }
  for (size_t p = 0; p < permutations.size(); ++p) {
    const Permutation& perm = permutations[p];
    if (perm.size() != dim) {
      return absl::InvalidArgumentError(
          absl::StrCat("pose ", p, " permutes ", perm.size(),
                       " values; the records hold ", dim));
    }
    std::vector<bool> seen(dim, false);
    for (size_t i = 0; i < dim; ++i) {
      const uint32_t j = perm[i];
      if (j >= dim || seen[j]) {
        return absl::InvalidArgumentError(absl::StrCat(
            "pose ", p, " is not a permutation (value ", j, " at ", i, ")"));
      }
      if ((i < g_size) != (j < g_size)) {
        return absl::InvalidArgumentError(absl::StrCat(
            "pose ", p, " moves a value between G and L (", j, " to ", i, ")"));
      }
      seen[j] = true;
    }
  }
  std::shared_ptr<PoseGroup> group(new PoseGroup());
  group->g_size_ = g_size;
  group->l_size_ = l_size;

  // Orbits: the connected components of i ~ perm[i].
  std::vector<uint32_t> parent(dim);
  std::iota(parent.begin(), parent.end(), 0u);
  for (const Permutation& perm : permutations) {
    for (uint32_t i = 0; i < dim; ++i) {
      const uint32_t a = Root(parent, i), b = Root(parent, perm[i]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<std::vector<uint32_t>> members(dim);
  for (uint32_t i = 0; i < dim; ++i) members[Root(parent, i)].push_back(i);
  std::vector<bool> fixed(dim, false);
  group->orbit_begin_.push_back(0);
  for (const std::vector<uint32_t>& orbit : members) {
    if (orbit.size() == 1) fixed[orbit.front()] = true;
    if (orbit.size() < 2) continue;
    group->orbit_coords_.insert(group->orbit_coords_.end(), orbit.begin(),
                                orbit.end());
    group->orbit_begin_.push_back(
        static_cast<uint32_t>(group->orbit_coords_.size()));
    group->largest_orbit_ = std::max(group->largest_orbit_, orbit.size());
  }
  // Runs of fixed and of moving coordinates, never across G | L.
  for (uint32_t i = 0; i < dim;) {
    uint32_t j = i + 1;
    const bool local = i >= g_size;
    while (j < dim && fixed[j] == fixed[i] && (j >= g_size) == local) ++j;
    AppendRun(i, j, local, fixed[i] ? j - i : kRunFloats,
              fixed[i] ? group->fixed_ : group->moving_);
    i = j;
  }
  group->permutations_ = std::move(permutations);
  return std::shared_ptr<const PoseGroup>(std::move(group));
}

void PoseGroup::Expand(absl::Span<const float* const> rows,
                       std::vector<float>& storage,
                       std::vector<const float*>& out) const {
  const size_t n = dim();
  storage.resize(rows.size() * permutations_.size() * n);
  out.clear();
  float* posed = storage.data();
  for (const float* row : rows) {
    for (const Permutation& perm : permutations_) {
      for (size_t i = 0; i < n; ++i) posed[i] = row[perm[i]];
      out.push_back(posed);
      posed += n;
    }
  }
}

void PoseGroup::Key(const float* row, float* key) const {
  std::memcpy(key, row, dim() * sizeof(float));
  float values[256];
  std::vector<float> large;
  for (size_t o = 0; o + 1 < orbit_begin_.size(); ++o) {
    const uint32_t* coords = orbit_coords_.data() + orbit_begin_[o];
    const size_t n = orbit_begin_[o + 1] - orbit_begin_[o];
    float* v = values;
    if (n > std::size(values)) {
      large.resize(n);
      v = large.data();
    }
    for (size_t i = 0; i < n; ++i) v[i] = row[coords[i]];
    std::sort(v, v + n);
    for (size_t i = 0; i < n; ++i) key[coords[i]] = v[i];
  }
}

}  // namespace radish::index
