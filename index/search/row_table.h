// RowTable: the index's in-memory descriptors, rows [G | L] in fixed-size
// chunks (an append never moves existing rows, so growth causes no copy
// spikes), with ids and document numbers. A document number names one
// version of one item: a replaced item gets a new one, so a pre-filter built
// earlier can tell stale points from live ones.
//
// Removal moves the last row into the hole (rows stay dense for scans).
//
// Keys: a table made with a key size keeps a second vector per row (a
// pose-invariant key, search/pose_group.h, that the pre-filter indexes),
// stored, moved and shared exactly as the rows are.
//
// Sharing: Freeze() hands out the chunks holding rows 0..size()-1 (shared
// ownership, no copy) to a reader that needs them unchanged for a while
// without the owner's lock: the pre-filter builds over them and keeps
// pointing into them, so the index holds one copy of each descriptor.
// Writes to a frozen row of a chunk still shared copy that chunk first
// (copy-on-write), so a frozen view never changes; appends past the frozen
// rows write in place (no reader looks there).
//
// Not thread-safe: the Index guards it (Freeze and writes exclusively).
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

  // An immutable view of rows 0..n-1 that keeps their chunks alive.
  struct Frozen {
    std::vector<std::shared_ptr<const float[]>> chunks;
    size_t n = 0;
    size_t dim = 0;
    const float* row(size_t i) const {
      return chunks[i / kChunkRows].get() + (i % kChunkRows) * dim;
    }
  };

  RowTable() = default;
  explicit RowTable(size_t dim, size_t key_dim = 0)
      : dim_(dim), key_dim_(key_dim) {}

  size_t dim() const { return dim_; }
  size_t key_dim() const { return key_dim_; }
  size_t size() const override { return ids_.size(); }
  const float* row(size_t i) const override {
    return chunks_[i / kChunkRows].get() + (i % kChunkRows) * dim_;
  }
  // Row i's key; key_dim() > 0 only.
  const float* key(size_t i) const {
    return key_chunks_[i / kChunkRows].get() + (i % kChunkRows) * key_dim_;
  }
  absl::string_view id(size_t i) const override { return ids_[i]; }
  uint64_t doc(size_t i) const { return docs_[i]; }

  // The id must not be present; `key` (key_dim() floats) is read only when
  // the table keeps keys.
  void Append(std::string id, uint64_t doc, const float* row,
              const float* key = nullptr);
  // Removes the row of `id` if present; returns its document number.
  std::optional<uint64_t> Remove(absl::string_view id);
  std::optional<size_t> FindId(absl::string_view id) const;
  std::optional<size_t> FindDoc(uint64_t doc) const;

  // Shares rows 0..size()-1 (file comment).
  Frozen Freeze();
  // Shares the keys of rows 0..size()-1 the same way.
  Frozen FreezeKeys();

  // Rows, ids and maps; chunks shared with a frozen view count once here.
  size_t memory_bytes() const;
  // Chunks copied because a frozen view still shared them.
  uint64_t copied_chunks() const { return copied_chunks_; }

 private:
  using Chunks = std::vector<std::shared_ptr<float[]>>;
  // For writing entry i of `chunks` (rows or keys, `dim` floats each):
  // copies its chunk first if a frozen view shares it.
  float* Writable(Chunks& chunks, size_t dim, size_t i);
  Frozen FreezeChunks(const Chunks& chunks, size_t dim);

  size_t dim_ = 0;
  size_t key_dim_ = 0;
  Chunks chunks_;
  Chunks key_chunks_;
  // Rows below this may be shared with a frozen view.
  size_t frozen_rows_ = 0;
  uint64_t copied_chunks_ = 0;
  std::vector<std::string> ids_;
  std::vector<uint64_t> docs_;
  absl::flat_hash_map<std::string, size_t> id_to_row_;
  absl::flat_hash_map<uint64_t, size_t> doc_to_row_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_ROW_TABLE_H_
