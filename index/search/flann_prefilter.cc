#include "index/search/flann_prefilter.h"

#include <algorithm>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "absl/container/inlined_vector.h"
#include "absl/strings/str_cat.h"
#include "flann/flann.hpp"
#include "index/distance/row_set.h"
#include "index/search/pivot_blocks.h"
#include "index/search/spare_threads.h"

namespace radish::index {
namespace {

// The seed of the FLANN index being built on this thread (Build sets it
// before constructing the index, whose centre chooser reads it).
thread_local unsigned flann_build_seed = 1;

// The trees [begin, end) a hierarchical-clustering search on this thread
// walks (one of Walks()'s two); all of them by default.
struct TreeRange {
  int begin = 0;
  int end = std::numeric_limits<int>::max();
};
thread_local TreeRange search_trees;

// The byte-coded pivots a search on this thread steers by (null: the float
// pivots) and the query prepared for them (ByteCodes::Prepare).
struct PivotWalk {
  const PivotBlocks* blocks = nullptr;
  const float* query = nullptr;
};
thread_local PivotWalk pivot_walk;

// The "archive" FLANN's serialize() is specialised for below: it walks a
// built tree and adds each internal node's pivots to `blocks`.
struct PivotCollector {
  PivotBlocks* blocks;
};

}  // namespace
}  // namespace radish::index

namespace flann {

// FLANN's RandomCenterChooser (hierarchical clustering and k-means) draws
// from a UniqueRandom that seeds itself from std::random_device, so no two
// builds over one content were alike, nor their recall (at 200k, recall@10
// moved by 0.02 between runs of one command). This one makes the same
// choice, distinct random points skipping duplicates, from a generator
// seeded with the spec's seed.
template <>
class RandomCenterChooser<radish::index::WeightedL1> final
    : public CenterChooser<radish::index::WeightedL1> {
 public:
  RandomCenterChooser(const radish::index::WeightedL1& distance,
                      const std::vector<float*>& points)
      : CenterChooser(distance, points),
        rng_(radish::index::flann_build_seed) {}

  void operator()(int k, int* indices, int indices_length, int* centers,
                  int& centers_length) override {
    // The first draws of a random permutation (a partial Fisher-Yates).
    order_.resize(static_cast<size_t>(indices_length));
    for (int i = 0; i < indices_length; ++i) order_[i] = i;
    int found = 0;
    for (int next = 0; next < indices_length && found < k; ++next) {
      std::uniform_int_distribution<int> pick(next, indices_length - 1);
      std::swap(order_[next], order_[pick(rng_)]);
      const int candidate = indices[order_[next]];
      bool duplicate = false;
      for (int j = 0; j < found && !duplicate; ++j) {
        duplicate =
            distance_(points_[candidate], points_[centers[j]], cols_) < 1e-16;
      }
      if (!duplicate) centers[found++] = candidate;
    }
    centers_length = found;
  }

 private:
  std::mt19937 rng_;
  std::vector<int> order_;
};

// FLANN's step of the hierarchical-clustering search (one node: a leaf's
// points checked, or the nearest child followed and the others queued), as
// FLANN writes it, and fetching the rows it reads a little ahead: each check
// reads one scattered row of dim floats, and waiting for one row at a time
// was most of a search (docs/performance.md). With a spare thread lent
// (one walk on an otherwise idle machine) a node's distances are computed
// in two halves, one on each core. The walk, the points checked and the
// distances are FLANN's, so proposals are the same.
template <>
template <>
void HierarchicalClusteringIndex<radish::index::WeightedL1>::findNN<false>(
    NodePtr node, ResultSet<DistanceType>& result, const ElementType* vec,
    int& checks, int maxChecks, Heap<BranchSt>* heap,
    DynamicBitset& checked) const {
  constexpr size_t kAhead = 2;  // rows in flight ahead of the one read
  const size_t row_bytes = veclen_ * sizeof(ElementType);
  // Distances from `vec` to rows[0, n) into out[0, n), in two halves when
  // this thread has a spare thread lent (SpareThreads::Split); each half
  // fetches its rows ahead. The distances are the same either way.
  // `row(i)` is row i's first byte, `bytes` its size, `distance(i)` its
  // distance from the query.
  auto distances = [&](size_t n, auto row, size_t bytes, auto distance,
                       DistanceType* out) {
    radish::index::SpareThreads::Split(n, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < std::min(begin + kAhead, end); ++i) {
        radish::index::PrefetchBytes(row(i), bytes);
      }
      for (size_t i = begin; i < end; ++i) {
        if (i + kAhead < end) {
          radish::index::PrefetchBytes(row(i + kAhead), bytes);
        }
        out[i] = distance(i);
      }
    });
  };
  auto row_distances = [&](size_t n, auto row, DistanceType* out) {
    distances(
        n, row, row_bytes,
        [&](size_t i) { return distance_(row(i), vec, veclen_); }, out);
  };
  if (node->childs.empty()) {
    if (checks >= maxChecks && result.full()) return;
    // The leaf's points not checked yet (a leaf holds a point once), then
    // added in the leaf's order as FLANN's loop adds them.
    absl::InlinedVector<const PointInfo*, 128> todo;
    for (const PointInfo& point : node->points) {
      if (!checked.test(point.index)) todo.push_back(&point);
    }
    absl::InlinedVector<DistanceType, 128> dist(todo.size());
    row_distances(
        todo.size(), [&](size_t i) { return todo[i]->point; }, dist.data());
    for (size_t i = 0; i < todo.size(); ++i) {
      result.addPoint(dist[i], todo[i]->index);
      checked.set(todo[i]->index);
      ++checks;
    }
    return;
  }
  const size_t branching = static_cast<size_t>(branching_);
  absl::InlinedVector<DistanceType, 64> domain(branching);
  // Read here: a lent thread computing half the distances has its own.
  const radish::index::PivotWalk walk = radish::index::pivot_walk;
  const uint8_t* block =
      walk.blocks == nullptr ? nullptr : walk.blocks->Find(node);
  if (block != nullptr) {
    const radish::index::ByteCodes& codes = walk.blocks->codes();
    distances(
        branching, [&](size_t i) { return block + i * veclen_; }, veclen_,
        [&](size_t i) {
          return codes.Distance(walk.query, block + i * veclen_);
        },
        domain.data());
  } else {
    row_distances(
        branching, [&](size_t i) { return node->childs[i]->pivot; },
        domain.data());
  }
  size_t best = 0;
  for (size_t i = 1; i < branching; ++i) {
    if (domain[i] < domain[best]) best = i;
  }
  for (size_t i = 0; i < branching; ++i) {
    if (i != best) heap->insert(BranchSt(node->childs[i], domain[i]));
  }
  findNN<false>(node->childs[best], result, vec, checks, maxChecks, heap,
                checked);
}

// FLANN's hierarchical-clustering search (the trees descended in turn, then
// the nearest branch queued anywhere until the checks are spent), over the
// trees of search_trees only, and with this thread's branch heap and
// checked-point set kept between searches: FLANN's own allocates a heap
// with room for every point (16 bytes each) and a fresh bitset per search.
template <>
template <>
void HierarchicalClusteringIndex<radish::index::WeightedL1>::
    findNeighborsWithRemoved<false>(ResultSet<DistanceType>& result,
                                    const ElementType* vec,
                                    const SearchParams& searchParams) const {
  struct Scratch {
    size_t size = 0;
    std::unique_ptr<Heap<BranchSt>> heap;
    DynamicBitset checked;
  };
  thread_local Scratch scratch;
  if (scratch.size != size_ || scratch.heap == nullptr) {
    scratch.heap = std::make_unique<Heap<BranchSt>>(static_cast<int>(size_));
    scratch.checked = DynamicBitset(size_);
    scratch.size = size_;
  } else {
    scratch.heap->clear();
    scratch.checked.reset();
  }
  Heap<BranchSt>* heap = scratch.heap.get();
  const int maxChecks = searchParams.checks;
  int checks = 0;
  const radish::index::TreeRange range = radish::index::search_trees;
  const int end = std::min(range.end, trees_);
  for (int i = std::max(range.begin, 0); i < end; ++i) {
    findNN<false>(tree_roots_[i], result, vec, checks, maxChecks, heap,
                  scratch.checked);
  }
  BranchSt branch;
  while (heap->popMin(branch) && (checks < maxChecks || !result.full())) {
    findNN<false>(branch.node, result, vec, checks, maxChecks, heap,
                  scratch.checked);
  }
}

// Not an archive: PivotCollector walks the built trees (serialize() is the
// one member template that can reach them) and adds each internal node's
// children's pivots to its PivotBlocks.
template <>
template <>
void HierarchicalClusteringIndex<radish::index::WeightedL1>::serialize<
    radish::index::PivotCollector>(radish::index::PivotCollector& ar) {
  std::vector<NodePtr> stack(tree_roots_.begin(), tree_roots_.end());
  std::vector<const float*> pivots;
  while (!stack.empty()) {
    NodePtr node = stack.back();
    stack.pop_back();
    if (node->childs.empty()) continue;
    pivots.clear();
    for (NodePtr child : node->childs) {
      pivots.push_back(child->pivot);
      stack.push_back(child);
    }
    ar.blocks->Add(node, pivots);
  }
}

}  // namespace flann

namespace radish::index {
namespace {

// A FLANN index whose points are given as row pointers: NNIndex keeps one
// pointer per point anyway (points_), so rows need not be one contiguous
// matrix; this fills points_ directly instead of through setDataset().
template <template <typename> class Base>
class RowPointerIndex final : public Base<WeightedL1> {
 public:
  RowPointerIndex(const flann::IndexParams& params, WeightedL1 distance,
                  const RowTable::Frozen& rows)
      : Base<WeightedL1>(params, distance) {
    // The index classes redeclare these private; name them in NNIndex,
    // where they are protected.
    using NN = flann::NNIndex<WeightedL1>;
    this->NN::size_ = rows.n;
    this->NN::veclen_ = rows.dim;
    this->NN::last_id_ = 0;
    this->NN::removed_ = false;
    this->NN::removed_count_ = 0;
    this->NN::points_.resize(rows.n);
    for (size_t i = 0; i < rows.n; ++i) {
      // FLANN declares points mutable but never writes through them.
      this->NN::points_[i] = const_cast<float*>(rows.row(i));
    }
  }
};

// The result set a weighted search fills: FLANN's own (as knnSearch picks
// it) holding each point at its distance times the point's weight. Only the
// points are weighed: the walk down the tree stays the plain one, which
// finds the query's region; weighing the pivots by their own weights led it
// astray (recall@10 of the contextual ranking 0.943 against 0.997 at 100k,
// docs/performance.md).
template <typename Inner>
class WeightedResultSet final : public flann::ResultSet<float> {
 public:
  // `plain_count` > 0 also keeps that many points by their plain distance.
  WeightedResultSet(size_t count, absl::Span<const float> weights,
                    size_t plain_count)
      : inner_(count), weights_(weights) {
    if (plain_count > 0) plain_.emplace(plain_count);
  }
  bool full() const override {
    return inner_.full() && (!plain_ || plain_->full());
  }
  void addPoint(float dist, size_t index) override {
    inner_.addPoint(dist * weights_[index], index);
    if (plain_) plain_->addPoint(dist, index);
  }
  float worstDist() const override { return inner_.worstDist(); }
  Inner& inner() { return inner_; }
  std::optional<flann::KNNSimpleResultSet<float>>& plain() { return plain_; }

 private:
  Inner inner_;
  absl::Span<const float> weights_;
  std::optional<flann::KNNSimpleResultSet<float>> plain_;
};

// The points of a FLANN result set, nearest first.
template <typename Set>
void PointsOf(Set& set, size_t n_points, std::vector<uint32_t>* out) {
  const size_t n = set.size();
  std::vector<size_t> indices(n);
  std::vector<float> dists(n);
  set.copy(indices.data(), dists.data(), n, /*sorted=*/true);
  out->clear();
  out->reserve(n);
  for (size_t i : indices) {
    if (i < n_points) out->push_back(static_cast<uint32_t>(i));
  }
}

// The `count` nearest points of two result sets together (a point in both
// once), nearest first, ties by index.
template <typename SetA, typename SetB>
void MergedPoints(SetA& a, SetB& b, size_t count, size_t n_points,
                  std::vector<uint32_t>* out) {
  std::vector<std::pair<float, size_t>> both;
  auto add = [&](auto& set) {
    const size_t n = set.size();
    std::vector<size_t> indices(n);
    std::vector<float> dists(n);
    set.copy(indices.data(), dists.data(), n, /*sorted=*/false);
    for (size_t i = 0; i < n; ++i) {
      if (indices[i] < n_points) both.emplace_back(dists[i], indices[i]);
    }
  };
  add(a);
  add(b);
  std::sort(both.begin(), both.end());
  out->clear();
  for (size_t i = 0; i < both.size() && out->size() < count; ++i) {
    if (i > 0 && both[i].second == both[i - 1].second) continue;
    out->push_back(static_cast<uint32_t>(both[i].second));
  }
}

// A built FLANN index and, for hierarchical clustering with byte-coded
// pivots, its pivot blocks.
struct BuiltIndex {
  std::unique_ptr<flann::NNIndex<WeightedL1>> flann;
  std::unique_ptr<PivotBlocks> pivots;
};

// One FLANN search of `query` into `set` over the trees `trees`.
absl::Status SearchTrees(const BuiltIndex& index, flann::ResultSet<float>& set,
                         const float* query, int checks, TreeRange trees) {
  search_trees = trees;
  if (index.pivots != nullptr) {
    thread_local std::vector<float> prepared;
    prepared.resize(index.pivots->codes().dim());
    index.pivots->codes().Prepare(query, prepared.data());
    pivot_walk = {index.pivots.get(), prepared.data()};
  }
  flann::SearchParams sp(checks);
  sp.cores = 1;  // callers parallelise across queries
  absl::Status st;
  try {
    index.flann->findNeighbors(set, query, sp);
  } catch (const std::exception& e) {
    st = absl::InternalError(absl::StrCat("FLANN search failed: ", e.what()));
  }
  search_trees = {};
  pivot_walk = {};
  return st;
}

// A hierarchical-clustering search of `query` with `checks` as `spec`
// walks it: one walk over every tree (FLANN's), its set given to take_one;
// or two, each over half the trees with half the checks, the second on a
// spare thread when one is idle (SpareThreads), both sets given to
// take_two. `checks` <= 0 means the spec's.
template <typename MakeSet, typename TakeOne, typename TakeTwo>
absl::Status Walks(const BuiltIndex& index, const PrefilterSpec& spec,
                   const float* query, int checks, MakeSet make_set,
                   TakeOne take_one, TakeTwo take_two) {
  if (checks <= 0) checks = spec.checks;
  auto a = make_set();
  if (spec.walks < 2 || spec.trees < 2) {
    // One walk: its nodes' distances in halves on a lent spare thread.
    SpareThreads::Lease lease;
    absl::Status st = SearchTrees(index, a, query, checks, {});
    if (st.ok()) take_one(a);
    return st;
  }
  auto b = make_set();
  const int mid = spec.trees / 2;
  absl::Status sa, sb;
  SpareThreads::ForSearches().RunPair(
      [&] {
        sa = SearchTrees(index, a, query, checks / 2, {0, mid});
      },
      [&] {
        sb = SearchTrees(index, b, query, checks - checks / 2,
                         {mid, spec.trees});
      });
  if (!sa.ok()) return sa;
  if (!sb.ok()) return sb;
  take_two(a, b);
  return absl::OkStatus();
}

}  // namespace

struct FlannPrefilter::Impl {
  BuiltIndex index;
};

FlannPrefilter::FlannPrefilter(const PrefilterSpec& spec, RowTable::Frozen rows)
    : spec_(spec), rows_(std::move(rows)), impl_(std::make_unique<Impl>()) {}

FlannPrefilter::~FlannPrefilter() = default;

absl::StatusOr<std::unique_ptr<CandidateSource>> FlannPrefilter::Build(
    const PrefilterSpec& spec, RowTable::Frozen rows, WeightedL1 distance) {
  if (rows.dim == 0 || rows.n == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("a FLANN pre-filter needs a non-empty n x ", rows.dim,
                     " point matrix; got ", rows.n, " rows"));
  }
  std::unique_ptr<FlannPrefilter> p(new FlannPrefilter(spec, std::move(rows)));
  try {
    // Seeding makes a build repeatable for a given content: the centre
    // chooser above reads flann_build_seed, FLANN's other choices rand().
    // (The kd-tree's shuffle seeds itself from std::random_device.)
    flann_build_seed = static_cast<unsigned>(spec.seed);
    flann::seed_random(static_cast<unsigned>(spec.seed));
    std::unique_ptr<flann::NNIndex<WeightedL1>> index;
    switch (spec.kind) {
      case PrefilterSpec::Kind::kFlannKdtree:
        index = std::make_unique<RowPointerIndex<flann::KDTreeIndex>>(
            flann::KDTreeIndexParams(spec.trees), distance, p->rows_);
        break;
      case PrefilterSpec::Kind::kFlannKmeans:
        index = std::make_unique<RowPointerIndex<flann::KMeansIndex>>(
            flann::KMeansIndexParams(spec.branching, spec.iterations), distance,
            p->rows_);
        break;
      case PrefilterSpec::Kind::kFlannHc:
        index = std::make_unique<
            RowPointerIndex<flann::HierarchicalClusteringIndex>>(
            flann::HierarchicalClusteringIndexParams(
                spec.branching, flann::FLANN_CENTERS_RANDOM, spec.trees,
                spec.leaf),
            distance, p->rows_);
        break;
      case PrefilterSpec::Kind::kExact:
        return absl::InvalidArgumentError("'exact' builds no FLANN index");
    }
    index->buildIndex();
    if (spec.kind == PrefilterSpec::Kind::kFlannHc &&
        spec.PivotBitsFor(/*keyed=*/false) == 8) {
      auto pivots = std::make_unique<PivotBlocks>();
      PivotCollector collector{pivots.get()};
      static_cast<RowPointerIndex<flann::HierarchicalClusteringIndex>&>(*index)
          .serialize(collector);
      std::vector<float> weights(p->rows_.dim);
      for (size_t d = 0; d < weights.size(); ++d) {
        weights[d] = distance.weight(d);
      }
      pivots->Finish(p->rows_.dim, weights);
      p->impl_->index.pivots = std::move(pivots);
    }
    p->impl_->index.flann = std::move(index);
  } catch (const std::exception& e) {
    return absl::InternalError(
        absl::StrCat("building the FLANN index failed: ", e.what()));
  }
  return std::unique_ptr<CandidateSource>(std::move(p));
}

size_t FlannPrefilter::memory_bytes() const {
  // The rows belong to the table (shared chunks); count FLANN's structure
  // and its point pointers only.
  size_t flann_bytes = 0;
  if (impl_->index.flann != nullptr) {
    flann_bytes = impl_->index.flann->usedMemory();
  }
  if (impl_->index.pivots != nullptr) {
    flann_bytes += impl_->index.pivots->memory_bytes();
  }
  return flann_bytes + rows_.n * sizeof(float*) +
         rows_.chunks.capacity() * sizeof(rows_.chunks[0]);
}

absl::Status FlannPrefilter::ProposeWeighted(
    const float* query, size_t count, int checks,
    absl::Span<const float> weights, size_t plain_count,
    std::vector<uint32_t>* out, std::vector<uint32_t>* plain_out) const {
  if (weights.size() != rows_.n) {
    return absl::InvalidArgumentError(
        absl::StrCat("a weighted proposal needs one weight a point (", rows_.n,
                     "); got ", weights.size()));
  }
  if (plain_out == nullptr) plain_count = 0;
  // The other kinds prune by the result set's worst distance, which would
  // mix weighted and plain distances.
  if (spec_.kind != PrefilterSpec::Kind::kFlannHc) {
    return CandidateSource::ProposeWeighted(query, count, checks, weights,
                                            plain_count, out, plain_out);
  }
  out->clear();
  if (plain_out != nullptr) plain_out->clear();
  count = std::min(count, rows_.n);
  plain_count = std::min(plain_count, rows_.n);
  if (count == 0 && plain_count == 0) return absl::OkStatus();
  auto run = [&](auto make_set) -> absl::Status {
    return Walks(
        impl_->index, spec_, query, checks, make_set,
        [&](auto& set) {
          PointsOf(set.inner(), rows_.n, out);
          if (set.plain()) PointsOf(*set.plain(), rows_.n, plain_out);
        },
        [&](auto& a, auto& b) {
          MergedPoints(a.inner(), b.inner(), count, rows_.n, out);
          if (a.plain()) {
            MergedPoints(*a.plain(), *b.plain(), plain_count, rows_.n,
                         plain_out);
          }
        });
  };
  // Sized as knnSearch sizes its own: a sorted array up to 250, a heap
  // past that.
  if (count > KNN_HEAP_THRESHOLD) {
    return run([&] {
      return WeightedResultSet<flann::KNNResultSet2<float>>(count, weights,
                                                            plain_count);
    });
  }
  return run([&] {
    return WeightedResultSet<flann::KNNSimpleResultSet<float>>(
        std::max<size_t>(count, 1), weights, plain_count);
  });
}

absl::Status FlannPrefilter::Propose(const float* query, size_t count,
                                     int checks,
                                     std::vector<uint32_t>* out) const {
  out->clear();
  count = std::min(count, rows_.n);
  if (count == 0) return absl::OkStatus();
  if (spec_.kind == PrefilterSpec::Kind::kFlannHc) {
    auto run = [&](auto make_set) -> absl::Status {
      return Walks(
          impl_->index, spec_, query, checks, make_set,
          [&](auto& set) { PointsOf(set, rows_.n, out); },
          [&](auto& a, auto& b) { MergedPoints(a, b, count, rows_.n, out); });
    };
    if (count > KNN_HEAP_THRESHOLD) {
      return run([&] { return flann::KNNResultSet2<float>(count); });
    }
    return run([&] { return flann::KNNSimpleResultSet<float>(count); });
  }
  std::vector<size_t> indices(count);
  std::vector<float> dists(count);
  flann::Matrix<float> q(const_cast<float*>(query), 1, rows_.dim);
  flann::Matrix<size_t> mi(indices.data(), 1, count);
  flann::Matrix<float> md(dists.data(), 1, count);
  flann::SearchParams sp(checks > 0 ? checks : spec_.checks);
  sp.cores = 1;  // callers parallelise across queries
  int found;
  try {
    found = impl_->index.flann->knnSearch(q, mi, md, count, sp);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("FLANN search failed: ", e.what()));
  }
  out->reserve(static_cast<size_t>(found));
  for (int i = 0; i < found; ++i) {
    // FLANN pads with -1 (as size_t) when it finds fewer than asked.
    if (indices[i] < rows_.n) out->push_back(static_cast<uint32_t>(indices[i]));
  }
  return absl::OkStatus();
}

}  // namespace radish::index
