#include "index/search/row_table.h"

#include <cstring>

#include "absl/strings/string_view.h"

namespace radish::index {

float* RowTable::Writable(Chunks& chunks, size_t dim, size_t i) {
  std::shared_ptr<float[]>& chunk = chunks[i / kChunkRows];
  // Only Freeze() adds owners, and it runs under the same exclusive lock as
  // this write, so use_count() cannot grow meanwhile.
  if (i < frozen_rows_ && chunk.use_count() > 1) {
    std::shared_ptr<float[]> copy(new float[kChunkRows * dim]);
    std::memcpy(copy.get(), chunk.get(), kChunkRows * dim * sizeof(float));
    chunk = std::move(copy);
    ++copied_chunks_;
  }
  return chunk.get() + (i % kChunkRows) * dim;
}

RowTable::Frozen RowTable::FreezeChunks(const Chunks& chunks, size_t dim) {
  Frozen f;
  f.n = ids_.size();
  f.dim = dim;
  f.chunks.assign(chunks.begin(),
                  chunks.begin() + (f.n + kChunkRows - 1) / kChunkRows);
  frozen_rows_ = f.n;
  return f;
}

RowTable::Frozen RowTable::Freeze() { return FreezeChunks(chunks_, dim_); }

RowTable::Frozen RowTable::FreezeKeys() {
  return FreezeChunks(key_chunks_, key_dim_);
}

void RowTable::Append(std::string id, uint64_t doc, const float* row,
                      const float* key) {
  const size_t r = ids_.size();
  if (r / kChunkRows == chunks_.size()) {
    chunks_.push_back(std::shared_ptr<float[]>(new float[kChunkRows * dim_]));
    if (key_dim_ > 0) {
      key_chunks_.push_back(
          std::shared_ptr<float[]>(new float[kChunkRows * key_dim_]));
    }
  }
  std::memcpy(Writable(chunks_, dim_, r), row, dim_ * sizeof(float));
  if (key_dim_ > 0) {
    std::memcpy(Writable(key_chunks_, key_dim_, r), key,
                key_dim_ * sizeof(float));
  }
  id_to_row_.emplace(id, r);
  doc_to_row_.emplace(doc, r);
  ids_.push_back(std::move(id));
  docs_.push_back(doc);
}

std::optional<uint64_t> RowTable::Remove(absl::string_view id) {
  auto it = id_to_row_.find(id);
  if (it == id_to_row_.end()) return std::nullopt;
  const size_t r = it->second;
  const uint64_t doc = docs_[r];
  id_to_row_.erase(it);
  doc_to_row_.erase(doc);
  const size_t last = ids_.size() - 1;
  if (r != last) {
    std::memcpy(Writable(chunks_, dim_, r), row(last), dim_ * sizeof(float));
    if (key_dim_ > 0) {
      std::memcpy(Writable(key_chunks_, key_dim_, r), key(last),
                  key_dim_ * sizeof(float));
    }
    ids_[r] = std::move(ids_[last]);
    docs_[r] = docs_[last];
    id_to_row_[ids_[r]] = r;
    doc_to_row_[docs_[r]] = r;
  }
  ids_.pop_back();
  docs_.pop_back();
  if (chunks_.size() > (ids_.size() + kChunkRows - 1) / kChunkRows) {
    chunks_.pop_back();
    if (key_dim_ > 0) key_chunks_.pop_back();
  }
  return doc;
}

std::optional<size_t> RowTable::FindId(absl::string_view id) const {
  auto it = id_to_row_.find(id);
  if (it == id_to_row_.end()) return std::nullopt;
  return it->second;
}

std::optional<size_t> RowTable::FindDoc(uint64_t doc) const {
  auto it = doc_to_row_.find(doc);
  if (it == doc_to_row_.end()) return std::nullopt;
  return it->second;
}

size_t RowTable::memory_bytes() const {
  size_t bytes = chunks_.size() * kChunkRows * (dim_ + key_dim_) * sizeof(float) +
                 docs_.capacity() * sizeof(uint64_t) +
                 ids_.capacity() * sizeof(std::string);
  for (const std::string& id : ids_) {
    if (id.capacity() > 15) bytes += id.capacity() + 1;
  }
  // flat_hash_map slots plus a control byte each.
  bytes += id_to_row_.capacity() * (sizeof(std::string) + sizeof(size_t) + 1);
  bytes += doc_to_row_.capacity() * (sizeof(uint64_t) + sizeof(size_t) + 1);
  return bytes;
}

}  // namespace radish::index
