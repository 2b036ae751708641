// RowSet: read access to descriptors laid out as rows [G | L] with their ids,
// the view the normalisers and scans take of whatever holds the rows.
//
// A set need not store its rows as floats (a keyed RowTable rebuilds them,
// search/row_table.h), so row(i, scratch) takes room for one row from the
// caller: a loop over rows passes one buffer for all of them (made once per
// scan, not per row), and a caller that keeps a row while reading another
// copies it or reads the other into a second buffer.
#ifndef RADISH_INDEX_DISTANCE_ROW_SET_H_
#define RADISH_INDEX_DISTANCE_ROW_SET_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "absl/types/span.h"

namespace radish::index {

class RowSet {
 public:
  virtual ~RowSet() = default;
  virtual size_t size() const = 0;
  // Row i, g_size + l_size floats: a pointer into the set, valid while the
  // set is unchanged, or row i written into `scratch` (room for g_size +
  // l_size floats) and `scratch` returned, valid until it is written again.
  virtual const float* row(size_t i, float* scratch) const = 0;
  virtual absl::string_view id(size_t i) const = 0;
  // A hint that row i is read soon: a set that keeps rows in memory starts
  // bringing them into cache, so that a loop over scattered rows (candidates)
  // need not wait for each in turn. Changes nothing a reader sees.
  virtual void Prefetch(size_t /*i*/) const {}
};

// Issues a prefetch for every cache line of [p, p + bytes).
inline void PrefetchBytes(const void* p, size_t bytes) {
  constexpr uintptr_t kLine = 64;
  const uintptr_t begin = reinterpret_cast<uintptr_t>(p);
  for (uintptr_t line = begin & ~(kLine - 1); line < begin + bytes;
       line += kLine) {
    __builtin_prefetch(reinterpret_cast<const void*>(line));
  }
}

// visit(r) for each r of `order`, in order, with rows.Prefetch(r) called
// `ahead` visits before, so that `visit` finds the row in cache; ahead 0
// fetches nothing (rows in order, which the hardware fetches itself).
template <typename Visit>
void VisitPrefetched(const RowSet& rows, absl::Span<const size_t> order,
                     size_t ahead, Visit visit) {
  for (size_t i = 0; i < std::min(ahead, order.size()); ++i) {
    rows.Prefetch(order[i]);
  }
  for (size_t i = 0; i < order.size(); ++i) {
    if (ahead > 0 && i + ahead < order.size()) {
      rows.Prefetch(order[i + ahead]);
    }
    visit(order[i]);
  }
}

// Row i of `rows` (`dim` floats) as a vector of its own.
inline std::vector<float> RowCopy(const RowSet& rows, size_t i, size_t dim) {
  std::vector<float> out(dim);
  const float* row = rows.row(i, out.data());
  if (row != out.data()) std::copy(row, row + dim, out.begin());
  return out;
}

// Rows in one contiguous buffer, for tests and small batches. Never uses
// scratch: row(i) needs none.
class DenseRowSet final : public RowSet {
 public:
  DenseRowSet(size_t dim) : dim_(dim) {}
  void Add(std::string id, const float* row) {
    ids_.push_back(std::move(id));
    data_.insert(data_.end(), row, row + dim_);
  }
  size_t size() const override { return ids_.size(); }
  const float* row(size_t i) const { return data_.data() + i * dim_; }
  const float* row(size_t i, float* /*scratch*/) const override {
    return row(i);
  }
  absl::string_view id(size_t i) const override { return ids_[i]; }
  void Prefetch(size_t i) const override {
    PrefetchBytes(row(i), dim_ * sizeof(float));
  }

 private:
  size_t dim_;
  std::vector<std::string> ids_;
  std::vector<float> data_;
};

// `a` followed by `b`.
class ConcatRowSet final : public RowSet {
 public:
  ConcatRowSet(const RowSet& a, const RowSet& b) : a_(a), b_(b) {}
  size_t size() const override { return a_.size() + b_.size(); }
  const float* row(size_t i, float* scratch) const override {
    return i < a_.size() ? a_.row(i, scratch) : b_.row(i - a_.size(), scratch);
  }
  absl::string_view id(size_t i) const override {
    return i < a_.size() ? a_.id(i) : b_.id(i - a_.size());
  }
  void Prefetch(size_t i) const override {
    i < a_.size() ? a_.Prefetch(i) : b_.Prefetch(i - a_.size());
  }

 private:
  const RowSet& a_;
  const RowSet& b_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_DISTANCE_ROW_SET_H_
