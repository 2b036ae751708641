#include "index/search/row_table.h"

#include <cstring>

#include "absl/strings/string_view.h"
#include "index/search/huge_page_array.h"
#include "index/search/orbit_ranks.h"

namespace radish::index {

RowTable::RowTable(size_t dim, std::shared_ptr<const PoseGroup> group)
    : dim_(dim),
      group_(std::move(group)),
      rank_size_(group_ != nullptr ? group_->moving_count() : 0) {}

const float* RowTable::row(size_t i, float* scratch) const {
  if (group_ == nullptr) return vector(i);
  DecodeRow(*group_, vector(i), ranks(i), scratch);
  return scratch;
}

template <typename T>
T* RowTable::Writable(Chunks<T>& chunks, size_t width, size_t i) {
  std::shared_ptr<T[]>& chunk = chunks[i / kChunkRows];
  // Only Freeze() adds owners, and it runs under the same exclusive lock as
  // this write, so use_count() cannot grow meanwhile.
  if (i < frozen_rows_ && chunk.use_count() > 1) {
    std::shared_ptr<T[]> copy = MakeHugePageArray<T>(kChunkRows * width);
    std::memcpy(copy.get(), chunk.get(), kChunkRows * width * sizeof(T));
    chunk = std::move(copy);
    ++copied_chunks_;
  }
  return chunk.get() + (i % kChunkRows) * width;
}

RowTable::Frozen RowTable::Freeze() {
  Frozen f;
  f.n = ids_.size();
  f.dim = dim_;
  f.chunks.assign(chunks_.begin(),
                  chunks_.begin() + (f.n + kChunkRows - 1) / kChunkRows);
  frozen_rows_ = f.n;
  return f;
}

void RowTable::Grow() {
  if (ids_.size() / kChunkRows < chunks_.size()) return;
  chunks_.push_back(MakeHugePageArray<float>(kChunkRows * dim_));
  if (group_ != nullptr) {
    rank_chunks_.push_back(MakeHugePageArray<uint8_t>(kChunkRows * rank_size_));
  }
}

void RowTable::AddId(std::string id, uint64_t doc) {
  const size_t r = ids_.size();
  id_to_row_.emplace(id, r);
  doc_to_row_.emplace(doc, r);
  ids_.push_back(std::move(id));
  docs_.push_back(doc);
}

void RowTable::Append(std::string id, uint64_t doc, const float* row) {
  const size_t r = ids_.size();
  Grow();
  if (group_ != nullptr) {
    EncodeRow(*group_, row, Writable(chunks_, dim_, r),
              Writable(rank_chunks_, rank_size_, r));
  } else {
    std::memcpy(Writable(chunks_, dim_, r), row, dim_ * sizeof(float));
  }
  AddId(std::move(id), doc);
}

void RowTable::AppendEncoded(std::string id, uint64_t doc, const float* key,
                             const uint8_t* ranks) {
  const size_t r = ids_.size();
  Grow();
  std::memcpy(Writable(chunks_, dim_, r), key, dim_ * sizeof(float));
  std::memcpy(Writable(rank_chunks_, rank_size_, r), ranks, rank_size_);
  AddId(std::move(id), doc);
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
    std::memcpy(Writable(chunks_, dim_, r), vector(last), dim_ * sizeof(float));
    if (group_ != nullptr) {
      std::memcpy(Writable(rank_chunks_, rank_size_, r), ranks(last),
                  rank_size_);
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
    if (group_ != nullptr) rank_chunks_.pop_back();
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
  size_t bytes = chunks_.size() * kChunkRows * dim_ * sizeof(float) +
                 rank_chunks_.size() * kChunkRows * rank_size_ +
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
