// RowTable: the index's in-memory descriptors, rows [G | L] in fixed-size
// chunks (an append never moves existing rows, so growth causes no copy
// spikes), with ids and document numbers. A document number names one
// version of one item: a replaced item gets a new one, so a pre-filter built
// earlier can tell stale points from live ones.
//
// Removal moves the last row into the hole (rows stay dense for scans).
// Chunks ask for transparent huge pages (huge_page_array.h): searches read
// rows scattered over all of them.
//
// Keyed tables: a table made with a pose group keeps each row as its
// pose-invariant key (search/pose_group.h, the vectors the pre-filter
// indexes) and its orbit ranks (orbit_ranks.h, one byte per moving
// coordinate) instead of its floats: row(i, scratch) rebuilds the row
// exactly into scratch, and the table holds 4 dim + moving bytes a row
// rather than 8 dim for row and key. Other tables keep the rows as floats
// and row(i, scratch) points into them.
//
// Sharing: Freeze() hands out the float chunks (the rows, or a keyed table's
// keys) holding rows 0..size()-1 (shared ownership, no copy) to a reader
// that needs them unchanged for a while without the owner's lock: the
// pre-filter builds over them and keeps pointing into them, so the index
// holds one copy of each vector. Writes to a frozen row of a chunk still
// shared copy that chunk first (copy-on-write; rank chunks alike, though
// nothing shares them now), so a frozen view never changes; appends past
// the frozen rows write in place (no reader looks there).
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
#include "index/search/pose_group.h"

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
  // Rows of `dim` floats; with `group` (of that dim, RanksFit), keyed (file
  // comment).
  explicit RowTable(size_t dim,
                    std::shared_ptr<const PoseGroup> group = nullptr);

  size_t dim() const { return dim_; }
  bool keyed() const { return group_ != nullptr; }
  size_t size() const override { return ids_.size(); }
  // Points into the table, or (keyed) rebuilds row i into `scratch`.
  const float* row(size_t i, float* scratch) const override;
  // Row i's key; keyed() only.
  const float* key(size_t i) const { return vector(i); }
  absl::string_view id(size_t i) const override { return ids_[i]; }
  // The row's floats (keyed: its key and its ranks).
  void Prefetch(size_t i) const override {
    PrefetchBytes(vector(i), dim_ * sizeof(float));
    if (group_ != nullptr) PrefetchBytes(ranks(i), rank_size_);
  }
  uint64_t doc(size_t i) const { return docs_[i]; }

  // The id must not be present. A keyed table encodes the row
  // (EncodeRow); AppendEncoded takes what EncodeRow made of it under the
  // table's group (keyed() only), for writers that encode before taking the
  // table's lock.
  void Append(std::string id, uint64_t doc, const float* row);
  void AppendEncoded(std::string id, uint64_t doc, const float* key,
                     const uint8_t* ranks);
  // Removes the row of `id` if present; returns its document number.
  std::optional<uint64_t> Remove(absl::string_view id);
  std::optional<size_t> FindId(absl::string_view id) const;
  std::optional<size_t> FindDoc(uint64_t doc) const;

  // Shares the rows (keyed: the keys) of rows 0..size()-1 (file comment).
  Frozen Freeze();

  // Rows (or keys and ranks), ids and maps; chunks shared with a frozen
  // view count once here.
  size_t memory_bytes() const;
  // Chunks copied because a frozen view still shared them.
  uint64_t copied_chunks() const { return copied_chunks_; }

 private:
  template <typename T>
  using Chunks = std::vector<std::shared_ptr<T[]>>;
  // For writing entry i of `chunks` (`width` values each): copies its chunk
  // first if a frozen view shares it.
  template <typename T>
  T* Writable(Chunks<T>& chunks, size_t width, size_t i);
  // The floats of row i: the row, or (keyed) its key.
  const float* vector(size_t i) const {
    return chunks_[i / kChunkRows].get() + (i % kChunkRows) * dim_;
  }
  const uint8_t* ranks(size_t i) const {
    return rank_chunks_[i / kChunkRows].get() + (i % kChunkRows) * rank_size_;
  }
  // Makes room for row size(), then the ids and maps of it.
  void Grow();
  void AddId(std::string id, uint64_t doc);

  size_t dim_ = 0;
  std::shared_ptr<const PoseGroup> group_;
  size_t rank_size_ = 0;  // bytes of ranks per row; keyed only
  Chunks<float> chunks_;
  Chunks<uint8_t> rank_chunks_;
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
