// RowSet: read access to descriptors laid out as rows [G | L] with their ids,
// the view the normalisers and scans take of whatever holds the rows.
#ifndef RADISH_INDEX_DISTANCE_ROW_SET_H_
#define RADISH_INDEX_DISTANCE_ROW_SET_H_

#include <cstddef>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace radish::index {

class RowSet {
 public:
  virtual ~RowSet() = default;
  virtual size_t size() const = 0;
  // g_size + l_size floats, valid while the set is unchanged.
  virtual const float* row(size_t i) const = 0;
  virtual absl::string_view id(size_t i) const = 0;
};

// Rows in one contiguous buffer, for tests and small batches.
class DenseRowSet final : public RowSet {
 public:
  DenseRowSet(size_t dim) : dim_(dim) {}
  void Add(std::string id, const float* row) {
    ids_.push_back(std::move(id));
    data_.insert(data_.end(), row, row + dim_);
  }
  size_t size() const override { return ids_.size(); }
  const float* row(size_t i) const override { return data_.data() + i * dim_; }
  absl::string_view id(size_t i) const override { return ids_[i]; }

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
  const float* row(size_t i) const override {
    return i < a_.size() ? a_.row(i) : b_.row(i - a_.size());
  }
  absl::string_view id(size_t i) const override {
    return i < a_.size() ? a_.id(i) : b_.id(i - a_.size());
  }

 private:
  const RowSet& a_;
  const RowSet& b_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_DISTANCE_ROW_SET_H_
