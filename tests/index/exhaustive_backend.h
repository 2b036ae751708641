// ExhaustiveBackend: a second VectorBackend (index/backend/vector_backend.h)
// for tests, shaped like a remote vector engine rather than like the local
// one. An ExhaustiveEngine plays the engine: it outlives the backends opened
// on it (a reopen is a new backend over the same engine), holds the records,
// the meta and the identity lock, and keeps every vector twice: raw [G | L]
// for exact re-ranking and scaled [G / (n_G M_g), L / (n_L M_l)] for
// proposals, which are a brute-force L1 scan over the scaled vectors. An
// engine's L1 has no per-dimension weights, so a change of the normalisers
// re-scales every stored vector; the engine counts them.
//
// Thread-safe: one lock around the engine (reads shared).
#ifndef RADISH_TESTS_INDEX_EXHAUSTIVE_BACKEND_H_
#define RADISH_TESTS_INDEX_EXHAUSTIVE_BACKEND_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "index/backend/vector_backend.h"
#include "index/sync.h"

namespace radish::index::testing {

class ExhaustiveEngine {
 public:
  // Vectors re-scaled because the normalisers changed, and how often.
  uint64_t rescaled_vectors() const;
  uint64_t rescales() const;

 private:
  friend class ExhaustiveBackend;

  // Live rows, dense: a removal moves the last row into the hole.
  class Rows final : public RowSet {
   public:
    size_t size() const override { return ids.size(); }
    const float* row(size_t i) const { return raw.data() + i * dim; }
    const float* row(size_t i, float* /*scratch*/) const override {
      return row(i);
    }
    absl::string_view id(size_t i) const override { return ids[i]; }

    size_t dim = 0;
    std::vector<std::string> ids;
    std::vector<float> raw;
    std::vector<float> scaled;
    absl::flat_hash_map<std::string, size_t> id_to_row;
  };

  // Scales `raw` (dim floats) into `out` with the current normalisers.
  void Scale(const float* raw, float* out) const
      ABSL_SHARED_LOCKS_REQUIRED(mu_);
  void Remove(absl::string_view id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  mutable Mutex mu_;
  std::optional<DescriptorIdentity> identity_ ABSL_GUARDED_BY(mu_);
  absl::flat_hash_map<std::string, DescriptorRecord> records_
      ABSL_GUARDED_BY(mu_);
  absl::flat_hash_map<std::string, std::string> meta_ ABSL_GUARDED_BY(mu_);
  Rows rows_ ABSL_GUARDED_BY(mu_);
  Normalisers scale_ ABSL_GUARDED_BY(mu_);
  uint64_t rescaled_vectors_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t rescales_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t writes_ ABSL_GUARDED_BY(mu_) = 0;
};

class ExhaustiveBackend final : public VectorBackend {
 public:
  explicit ExhaustiveBackend(std::shared_ptr<ExhaustiveEngine> engine)
      : engine_(std::move(engine)) {}

  std::optional<std::string> GetMeta(absl::string_view key) const override;
  absl::Status Write(WriteBatch batch, Normalisers normalisers) override;
  void Rescale(Normalisers normalisers) override;
  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const override;
  absl::Status ScanAfter(
      absl::string_view after,
      absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn)
      const override;
  absl::Status Read(
      absl::FunctionRef<absl::Status(const BackendView&)> fn) const override;
  BackendStats Stats() const override;
  absl::Status Compact() override { return absl::OkStatus(); }
  void WaitForIdleForTesting() override {}

 private:
  class View;
  // Re-scales every stored vector if `m` differs from the engine's scale.
  static void RescaleLocked(ExhaustiveEngine& e, Normalisers m)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(e.mu_);

  const std::shared_ptr<ExhaustiveEngine> engine_;
};

}  // namespace radish::index::testing

#endif  // RADISH_TESTS_INDEX_EXHAUSTIVE_BACKEND_H_
