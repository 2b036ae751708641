// VectorBackend: where the index's vectors live and how candidates for a query
// are proposed (style §5 seams). The Index (index.h) keeps what is radish's
// own above it: the API, request and batch validation, the identity lock
// check, the global normalisers (their state machine and its persistence as
// batch meta) and the exact ranking. A backend keeps the records durably, the
// raw rows [G | L], and a candidate source in the scaled L1 space
// [G / (n_G M_g), L / (n_L M_l)] under the normalisers it was last given.
//
// Implementations: LocalBackend (local_backend.h: a DescriptorStore, a
// RowTable and the FLANN pre-filter, the default) and, for tests, an
// exhaustive in-memory one (tests/index/exhaustive_backend.h) that proposes
// by brute force as a remote vector engine would. A remote engine (e.g. a
// distributed Qdrant collection with the Manhattan distance) is one more
// implementation: docs/scaling.md.
//
// Thread-safety: every method may be called from any thread. Writes come one
// at a time (the Index serialises them); reads run concurrently with each
// other and with a write's durable step, and see a write all at once.
#ifndef RADISH_INDEX_BACKEND_VECTOR_BACKEND_H_
#define RADISH_INDEX_BACKEND_VECTOR_BACKEND_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/descriptor_record.h"
#include "index/distance/metric.h"
#include "index/distance/row_set.h"
#include "index/storage/store.h"

namespace radish::index {

// Weights for a weighted proposal (BackendView::ProposeWeighted), one for
// each point of one build of the backend's candidate source.
struct ProposalWeights {
  uint64_t source_build = 0;  // 0: none (proposals are plain)
  std::vector<float> by_point;
};

// What a weighted proposal gives: row numbers by weighted distance, and
// those nearest by the plain distance among the items the same search
// checked (each with the items not indexed yet, as Propose() adds them).
struct WeightedProposals {
  std::vector<size_t> weighted;
  std::vector<size_t> plain;
};

// A consistent view of the backend's rows, valid only inside Read().
class BackendView {
 public:
  virtual ~BackendView() = default;
  // The locked identity; nullopt until the first put.
  virtual const std::optional<DescriptorIdentity>& identity() const = 0;
  // Every live row, [G | L], for exact scans and the normalisers.
  virtual const RowSet& rows() const = 0;
  virtual std::optional<size_t> FindId(absl::string_view id) const = 0;
  // The normalisers published with these rows (the last Write or Rescale).
  virtual Normalisers normalisers() const = 0;
  // Row numbers in rows() of items near raw row `query` in the scaled L1
  // space, about `count` of them plus any the candidate source has not
  // indexed yet (duplicates allowed); `checks` > 0 overrides the source's
  // effort. nullopt: no candidate source for this set (too small, not built
  // yet, or `exact` configured): the caller scans rows() instead.
  virtual absl::StatusOr<std::optional<std::vector<size_t>>> Propose(
      const float* query, size_t count, int checks) const = 0;
  // Whether the backend keeps every row's pose-invariant key
  // (search/pose_group.h, under the identity's pose group) and proposes in
  // key space: then one Propose() of a query serves all its poses, and
  // key(row) is valid. False by default: Propose() compares raw rows.
  virtual bool keyed() const { return false; }
  // Which build of the candidate source this view proposes with; 0: none,
  // or one that cannot weigh.
  virtual uint64_t source_build() const { return 0; }
  // Weights for the current source's points: weight(row) for each point
  // whose item is still in rows(), `absent` for the others. Empty (build 0)
  // without a source.
  virtual ProposalWeights MakeProposalWeights(
      absl::FunctionRef<float(size_t row)> /*weight*/, float /*absent*/) const {
    return {};
  }
  // Propose() of `count` with the distance to each indexed item multiplied
  // by its weight, and the `plain_count` nearest by plain distance from the
  // same search, when `weights` were made for the current source; else one
  // plain Propose() of the larger count for both.
  virtual absl::StatusOr<std::optional<WeightedProposals>> ProposeWeighted(
      const float* query, size_t count, int checks,
      const ProposalWeights& /*weights*/, size_t plain_count) const {
    absl::StatusOr<std::optional<std::vector<size_t>>> p =
        Propose(query, std::max(count, plain_count), checks);
    if (!p.ok()) return p.status();
    if (!p->has_value()) return std::nullopt;
    return WeightedProposals{**p, **p};
  }
  virtual const float* key(size_t /*row*/) const { return nullptr; }
};

struct BackendStats {
  std::string prefilter;  // the candidate source's spec, as built (no auto)
  uint64_t prefilter_items = 0;  // items the current source indexes
  uint64_t pending_items = 0;    // written since, proposed by a scan
  uint64_t prefilter_builds = 0;
  double last_build_seconds = 0;
  uint64_t memory_bytes = 0;  // rows, ids, maps and source, estimated
  StoreStats store;
};

class VectorBackend {
 public:
  virtual ~VectorBackend() = default;

  // Meta the layer above wrote with its batches (the normaliser state).
  virtual std::optional<std::string> GetMeta(absl::string_view key) const = 0;

  // Applies `batch` (already validated by the Index: ids unique and present
  // for deletes, one identity) atomically and durably, then makes it visible
  // to readers together with `normalisers`, the normalisers after the batch.
  // A batch may be meta only (RecomputeNormalisers). On error nothing
  // changed.
  virtual absl::Status Write(WriteBatch batch, Normalisers normalisers) = 0;
  // The normalisers changed without a write (after opening): the candidate
  // space must follow them (rebuild or re-scale the stored vectors).
  virtual void Rescale(Normalisers normalisers) = 0;
  // While held (a bulk load, bulk_load.h), writes do not rebuild the
  // candidate source; releasing it rebuilds once if wanted. A no-op where
  // nothing is rebuilt.
  virtual void HoldCandidateSource(bool /*hold*/) {}

  // NotFound for an unknown id.
  virtual absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const = 0;
  // As DescriptorStore::ScanAfter: the records after `after`, in id order.
  virtual absl::Status ScanAfter(
      absl::string_view after,
      absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn) const = 0;
  // Runs `fn` over a view that no write changes while it runs.
  virtual absl::Status Read(
      absl::FunctionRef<absl::Status(const BackendView&)> fn) const = 0;

  virtual BackendStats Stats() const = 0;
  // Lets durable files stop growing with dead records (no-op where none).
  virtual absl::Status Compact() = 0;
  // Blocks until no background work (a candidate source build) is queued.
  virtual void WaitForIdleForTesting() = 0;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_BACKEND_VECTOR_BACKEND_H_
