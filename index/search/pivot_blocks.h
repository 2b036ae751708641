// PivotBlocks: the pivots of each node of a clustering tree kept together
// as byte codes (distance/byte_codes.h), so that a walk down the tree reads
// a node's pivots as one short stream instead of one scattered float row
// each.
//
// Why. A hierarchical-clustering search compares the query with all
// `branching` pivots of every node it passes, in each of its trees: at 1M
// with the 540-float record, a search of checks 144 spent 3.5 times as long
// in its pivots' loop as in its points' (a profile), and those rows were
// most of its wait (docs/performance.md, "Pivots in bytes"). As bytes a
// node's 32 pivots are 17 KB in a row instead of 32 rows of 2 KB anywhere.
//
// The codes only steer the walk (which child first, which branch next);
// the points it checks are compared by their exact rows. Built once after
// the tree (Add for each node, then Finish) and read-only after, so any
// number of searches read it at once.
#ifndef RADISH_INDEX_SEARCH_PIVOT_BLOCKS_H_
#define RADISH_INDEX_SEARCH_PIVOT_BLOCKS_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/types/span.h"
#include "index/distance/byte_codes.h"

namespace radish::index {

class PivotBlocks {
 public:
  // Collecting: `node`'s children's pivots (each dim floats, read until
  // Finish), in the children's order. A node is added once.
  void Add(const void* node, absl::Span<const float* const> pivots);
  // Fits the codes to every pivot added (ByteCodes::Fit, per-coordinate
  // `weights`) and encodes them.
  void Finish(size_t dim, absl::Span<const float> weights);

  const ByteCodes& codes() const { return codes_; }
  // The codes of `node`'s children's pivots, one after another (dim bytes
  // each); null for a node not added.
  const uint8_t* Find(const void* node) const {
    auto it = offset_of_.find(node);
    return it == offset_of_.end() ? nullptr : bytes_.get() + it->second;
  }
  size_t memory_bytes() const;

 private:
  ByteCodes codes_;
  absl::flat_hash_map<const void*, size_t> offset_of_;  // into bytes_
  std::vector<const float*> pending_;  // every pivot added, until Finish
  std::shared_ptr<uint8_t[]> bytes_;
  size_t pivots_ = 0;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_PIVOT_BLOCKS_H_
