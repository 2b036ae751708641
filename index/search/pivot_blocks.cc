#include "index/search/pivot_blocks.h"

#include <algorithm>

#include "index/search/huge_page_array.h"

namespace radish::index {

void PivotBlocks::Add(const void* node, absl::Span<const float* const> pivots) {
  // Offsets count pivots until Finish knows the dimension.
  offset_of_.emplace(node, pending_.size());
  pending_.insert(pending_.end(), pivots.begin(), pivots.end());
}

void PivotBlocks::Finish(size_t dim, absl::Span<const float> weights) {
  codes_ = ByteCodes::Fit(pending_, dim, weights);
  pivots_ = pending_.size();
  // Huge pages: the blocks are read scattered like the rows (one per node
  // passed), tens of megabytes at 1M.
  bytes_ = MakeHugePageArray<uint8_t>(std::max<size_t>(pivots_ * dim, 1));
  for (size_t i = 0; i < pivots_; ++i) {
    codes_.Encode(pending_[i], bytes_.get() + i * dim);
  }
  for (auto& [node, offset] : offset_of_) offset *= dim;
  pending_.clear();
  pending_.shrink_to_fit();
}

size_t PivotBlocks::memory_bytes() const {
  return pivots_ * codes_.dim() + codes_.dim() * 4 * sizeof(float) +
         offset_of_.capacity() * (sizeof(const void*) + sizeof(size_t) + 1);
}

}  // namespace radish::index
