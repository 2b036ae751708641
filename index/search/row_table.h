// RowTable: the index's in-memory descriptors, rows [G | L] in fixed-size
// chunks (an append never moves existing rows, so growth causes no copy
// spikes), with ids and document numbers. A document number names one
// version of one item: a replaced item gets a new one, so a pre-filter built
// earlier can tell stale points from live ones.
//
// Removal moves the last row into the hole (rows stay dense for scans).
// Not thread-safe: the Index guards it.
#ifndef RADISH_INDEX_SEARCH_ROW_TABLE_H_
#define RADISH_INDEX_SEARCH_ROW_TABLE_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/string_view.h"
#include "index/distance/row_set.h"

namespace radish::index {

class RowTable final : public RowSet {
 public:
  static constexpr size_t kChunkRows = 1024;

  RowTable() = default;
  explicit RowTable(size_t dim) : dim_(dim) {}

  size_t dim() const { return dim_; }
  size_t size() const override { return ids_.size(); }
  const float* row(size_t i) const override {
    return chunks_[i / kChunkRows].get() + (i % kChunkRows) * dim_;
  }
  absl::string_view id(size_t i) const override { return ids_[i]; }
  uint64_t doc(size_t i) const { return docs_[i]; }

  // The id must not be present.
  void Append(std::string id, uint64_t doc, const float* row);
  // Removes the row of `id` if present; returns its document number.
  std::optional<uint64_t> Remove(absl::string_view id);
  std::optional<size_t> FindId(absl::string_view id) const;
  std::optional<size_t> FindDoc(uint64_t doc) const;

  size_t memory_bytes() const;

 private:
  float* mutable_row(size_t i) {
    return chunks_[i / kChunkRows].get() + (i % kChunkRows) * dim_;
  }

  size_t dim_ = 0;
  std::vector<std::unique_ptr<float[]>> chunks_;
  std::vector<std::string> ids_;
  std::vector<uint64_t> docs_;
  absl::flat_hash_map<std::string, size_t> id_to_row_;
  absl::flat_hash_map<uint64_t, size_t> doc_to_row_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_ROW_TABLE_H_
