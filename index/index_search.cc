// Index::Impl's searches (index_impl.h) and the context radii they rank
// with.
#include <algorithm>
#include <atomic>
#include <optional>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "index/index_impl.h"
#include "index/search/neighbour_walk.h"
#include "index/search/spare_threads.h"
#include "index/search/weighting.h"

namespace radish::index {
namespace {

// Items a radius thread takes per read of the backend: a writer waits for
// at most this many searches.
constexpr size_t kContextChunk = 256;

// Calls visit(view, group, i, follow) for every item i < n, on `threads`
// threads taking their items along the neighbourhoods `visit` leaves in
// `follow` (items, nearest first: search/neighbour_walk.h), so that the rows
// each search reads are still in cache from the last. A thread takes up to
// kContextChunk items per with_view() call, which gives it the view to
// read and the view's pose group. These threads keep the cores busy, so each
// search's pre-filter walks stay on its own thread. The first error any of them
// met, or Cancelled once `stop` is set.
absl::Status WalkNeighbourhoods(
    size_t n, size_t threads,
    absl::FunctionRef<absl::Status(
        absl::FunctionRef<absl::Status(const BackendView&, const PoseGroup*)>)>
        with_view,
    absl::FunctionRef<absl::Status(const BackendView&, const PoseGroup*, size_t,
                                   std::vector<size_t>&)>
        visit,
    const std::atomic<bool>* stop = nullptr) {
  NeighbourWalk walk(n);
  std::atomic<bool> failed{false};
  std::vector<absl::Status> status(threads);
  auto work = [&](size_t t) {
    SpareThreads::KeepHalvesHere keep;
    NeighbourWalk::Cursor cursor;
    std::vector<size_t> follow;
    for (bool more = true; more && !failed.load(std::memory_order_relaxed);) {
      if (stop != nullptr && stop->load()) {
        status[t] = absl::CancelledError("the index is closing");
        return;
      }
      status[t] =
          with_view([&](const BackendView& view, const PoseGroup* group) {
            for (size_t taken = 0; taken < kContextChunk; ++taken) {
              const std::optional<size_t> i = walk.Next(cursor);
              if (!i) {
                more = false;
                break;
              }
              follow.clear();
              if (absl::Status s = visit(view, group, *i, follow); !s.ok()) {
                return s;
              }
              walk.Follow(cursor, follow);
            }
            return absl::OkStatus();
          });
      if (!status[t].ok()) failed = true;
    }
  };
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  for (const absl::Status& st : status) {
    if (!st.ok()) return st;
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status Index::Impl::ValidateSearch(const SearchOptions& o) const {
  if (o.k < 1 || o.k > options_.max_k) {
    return absl::InvalidArgumentError(absl::StrCat(
        "k = ", o.k, " is out of range; it must be 1..", options_.max_k));
  }
  if (o.candidate_factor < 0 ||
      o.candidate_factor > options_.max_candidate_factor) {
    return absl::InvalidArgumentError(
        absl::StrCat("candidate_factor = ", o.candidate_factor,
                     " is out of range; it must be 0 (the index's) or 1..",
                     options_.max_candidate_factor));
  }
  if (o.checks < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("checks = ", o.checks, " must be >= 0 (0: the default)"));
  }
  if (o.context_k < 0 || o.context_k > options_.max_context_k) {
    return absl::InvalidArgumentError(absl::StrCat(
        "context_k = ", o.context_k, " is out of range; it must be 0 (off)..",
        options_.max_context_k));
  }
  if (o.context_k > 0 && (o.component != Component::kHybrid ||
                          o.normalisation != Normalisation::kGlobal)) {
    return absl::InvalidArgumentError(
        "contextual ranking (context_k > 0) needs the hybrid component and "
        "global normalisation");
  }
  return ValidateWeightLocal(o.weight_local);
}

absl::StatusOr<std::vector<SearchResult>> Index::Impl::Search(
    absl::Span<const Descriptor> poses, const SearchOptions& options) const {
  if (absl::Status s = ValidateSearch(options); !s.ok()) return s;
  if (absl::Status s = CheckNotLoading("a search"); !s.ok()) return s;
  auto label = [&](size_t i) {
    return poses.size() == 1 ? std::string("the query")
                             : absl::StrCat("query pose ", i);
  };
  for (size_t i = 0; i < poses.size(); ++i) {
    if (absl::Status s = ValidateDescriptor(poses[i], label(i)); !s.ok()) {
      return s;
    }
  }
  return ReadRanked([&](const BackendView& view)
                        -> absl::StatusOr<std::vector<SearchResult>> {
    if (!view.identity()) return std::vector<SearchResult>{};
    std::vector<std::vector<float>> rows;
    std::vector<const float*> pointers;
    rows.reserve(poses.size());
    for (size_t i = 0; i < poses.size(); ++i) {
      if (absl::Status c = CheckIdentity(*view.identity(), poses[i], label(i));
          !c.ok()) {
        return c;
      }
      if (absl::Status c = CheckValues(*view.identity(), poses[i], label(i));
          !c.ok()) {
        return c;
      }
      rows.push_back(RowOf(poses[i]));
      pointers.push_back(rows.back().data());
    }
    return Ranked(view, RankQuery{pointers, std::nullopt}, options);
  });
}

absl::StatusOr<std::vector<SearchResult>> Index::Impl::SearchById(
    absl::string_view id, const SearchOptions& options) const {
  if (absl::Status s = ValidateSearch(options); !s.ok()) return s;
  if (absl::Status s = ValidateId(id, "the query id"); !s.ok()) return s;
  if (absl::Status s = CheckNotLoading("a search"); !s.ok()) return s;
  return ReadRanked([&](const BackendView& view)
                        -> absl::StatusOr<std::vector<SearchResult>> {
    std::optional<size_t> row = view.FindId(id);
    if (!row) {
      return absl::NotFoundError(absl::StrCat("no item with id ", QuoteId(id)));
    }
    const RowSet& rows = view.rows();
    const size_t dim = view.identity()->g_size + view.identity()->l_size;
    const std::vector<float> q = RowCopy(rows, *row, dim);
    const float* pose = q.data();
    return Ranked(view, RankQuery{absl::MakeConstSpan(&pose, 1), *row},
                  options);
  });
}

absl::StatusOr<std::vector<SearchResult>> Index::Impl::ReadRanked(
    absl::FunctionRef<
        absl::StatusOr<std::vector<SearchResult>>(const BackendView&)>
        rank) const {
  std::vector<SearchResult> results;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    absl::StatusOr<std::vector<SearchResult>> r = rank(view);
    if (!r.ok()) return r.status();
    results = *std::move(r);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return results;
}

absl::StatusOr<std::vector<SearchResult>> Index::Impl::Ranked(
    const BackendView& view, const RankQuery& query,
    const SearchOptions& options) const {
  const std::shared_ptr<const PoseGroup> group = PosesOf(*view.identity());
  // Named: RankInputs refers to it.
  auto with_context = [&](ContextKey key, const Normalisers& m,
                          absl::FunctionRef<void(const ContextTable&)> use) {
    return context_->Use(
        key, generation_.load(std::memory_order_acquire), view.rows().size(), m,
        [&] { return ComputeContextOver(view, key, m); }, use);
  };
  auto weights = [&](const ContextTable& radii) {
    return context_weights_.For(view, radii);
  };
  // The whole search counts as busy, so that no other search's lent thread
  // competes with its ranking; a thread lent to it speeds its walk.
  SpareThreads::Lease lease;
  return Rank(
      RankInputs{view, group.get(), with_context, weights, ContextSearch()},
      query, WithDefaultEffort(options, options_));
}

NeighbourSearch Index::Impl::ContextSearch() const {
  return {options_.context_checks, options_.context_candidate_factor};
}

size_t Index::Impl::ContextThreads(size_t work_units) const {
  return std::clamp<size_t>(
      options_.context_threads > 0
          ? static_cast<size_t>(options_.context_threads)
          : std::max(1u, std::thread::hardware_concurrency()),
      1, std::max<size_t>(work_units, 1));
}

absl::StatusOr<ContextTable> Index::Impl::ComputeContextOver(
    const BackendView& view, ContextKey key, const Normalisers& m) const {
  const RowSet& rows = view.rows();
  const PoseGroup* group = PosesOf(*view.identity()).get();
  const NeighbourSearch effort = ContextSearch();
  std::vector<Neighbourhood> found(rows.size());
  // The caller's view stays read-locked until every thread is done.
  absl::Status s = WalkNeighbourhoods(
      rows.size(),
      ContextThreads((rows.size() + kContextChunk - 1) / kContextChunk),
      [&](absl::FunctionRef<absl::Status(const BackendView&, const PoseGroup*)>
              run) { return run(view, group); },
      [&](const BackendView& v, const PoseGroup* g, size_t r,
          std::vector<size_t>& follow) {
        absl::StatusOr<Neighbourhood> n =
            StoredNeighbourhood(v, g, r, key.k, m, effort, &follow);
        if (!n.ok()) return n.status();
        found[r] = *std::move(n);
        return absl::OkStatus();
      });
  if (!s.ok()) return s;
  ContextTable out;
  out.key = key;
  out.m = m;
  out.by_id.reserve(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    out.by_id.emplace(rows.id(r), std::move(found[r]));
  }
  return out;
}

absl::StatusOr<ContextTable> Index::Impl::ComputeContextInChunks(
    ContextKey key, const std::atomic<bool>& stop) const {
  ContextTable out;
  out.key = key;
  out.generation = generation_.load(std::memory_order_acquire);
  std::vector<std::string> ids;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    ids.reserve(view.rows().size());
    for (size_t r = 0; r < view.rows().size(); ++r) {
      ids.emplace_back(view.rows().id(r));
    }
    out.m = WeightedNormalisers(view.normalisers(), key.weight_local);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  // Each thread reads the backend for a chunk of items at a time, so writers
  // wait at most one chunk. Writes meanwhile are applied after
  // (ContextCache), under the normalisers read above.
  std::vector<std::optional<Neighbourhood>> found(ids.size());
  const NeighbourSearch effort = ContextSearch();
  s = WalkNeighbourhoods(
      ids.size(),
      ContextThreads((ids.size() + kContextChunk - 1) / kContextChunk),
      [&](absl::FunctionRef<absl::Status(const BackendView&, const PoseGroup*)>
              run) {
        return backend_->Read([&](const BackendView& view) {
          return run(view, PosesOf(*view.identity()).get());
        });
      },
      [&](const BackendView& view, const PoseGroup* group, size_t i,
          std::vector<size_t>& follow) {
        std::optional<size_t> row = view.FindId(ids[i]);
        if (!row) return absl::OkStatus();  // deleted since
        absl::StatusOr<Neighbourhood> n = StoredNeighbourhood(
            view, group, *row, key.k, out.m, effort, &follow);
        if (!n.ok()) return n.status();
        found[i] = *std::move(n);
        // A row is item `row` of `ids` until a delete moves rows; the walk
        // follows only those (the order changes no result).
        follow.erase(std::remove_if(follow.begin(), follow.end(),
                                    [&](size_t r) {
                                      return r >= ids.size() ||
                                             view.rows().id(r) != ids[r];
                                    }),
                     follow.end());
        return absl::OkStatus();
      },
      &stop);
  if (!s.ok()) return s;
  out.by_id.reserve(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    if (found[i]) out.by_id.emplace(std::move(ids[i]), *std::move(found[i]));
  }
  return out;
}

absl::StatusOr<ContextChanges> Index::Impl::ApplyContextWrite(
    const ContextTable& table, const ContextWrite& write) const {
  const size_t k = table.key.k;
  const NeighbourSearch effort = ContextSearch();
  // Neighbourhoods changed so far by this write, over the table's.
  absl::flat_hash_map<std::string, Neighbourhood> changed;
  auto current = [&](absl::string_view id) -> const Neighbourhood* {
    if (auto it = changed.find(id); it != changed.end()) return &it->second;
    if (auto it = table.by_id.find(id); it != table.by_id.end()) {
      return &it->second;
    }
    return nullptr;
  };
  ContextChanges out;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    if (!view.identity()) return absl::OkStatus();
    const PoseGroup* group = PosesOf(*view.identity()).get();
    const RowSet& rows = view.rows();
    if (!write.removed_row.empty()) {
      // Whoever held the removed item among their k nearest (its distance
      // at most their k-th) is searched again.
      std::vector<size_t> held;
      absl::Status near = ForEachNearRow(
          view, group, write.removed_row.data(), k, table.m, effort,
          [&](size_t r) {
            const Neighbourhood* n = current(rows.id(r));
            return n == nullptr ? -1.0 : EntryBound(*n, k) * (1 + 1e-9);
          },
          [&](size_t r, double) { held.push_back(r); });
      if (!near.ok()) return near;
      for (size_t r : held) {
        absl::StatusOr<Neighbourhood> n =
            StoredNeighbourhood(view, group, r, k, table.m, effort);
        if (!n.ok()) return n.status();
        changed[rows.id(r)] = *std::move(n);
      }
      if (!write.inserted) out.erase.push_back(write.id);
    }
    if (!write.inserted) return absl::OkStatus();
    const std::optional<size_t> row = view.FindId(write.id);
    if (!row) {  // removed again since
      out.erase.push_back(write.id);
      return absl::OkStatus();
    }
    absl::StatusOr<Neighbourhood> own =
        StoredNeighbourhood(view, group, *row, k, table.m, effort);
    if (!own.ok()) return own.status();
    changed[write.id] = *std::move(own);
    // It enters the neighbourhood of every item it is nearer to than their
    // k-th neighbour.
    std::vector<std::pair<size_t, double>> nearer;
    const std::vector<float> inserted =
        RowCopy(rows, *row, view.identity()->g_size + view.identity()->l_size);
    absl::Status near = ForEachNearRow(
        view, group, inserted.data(), k, table.m, effort,
        [&](size_t r) {
          if (r == *row) return -1.0;
          const Neighbourhood* n = current(rows.id(r));
          return n == nullptr ? -1.0 : EntryBound(*n, k);
        },
        [&](size_t r, double d) { nearer.emplace_back(r, d); });
    if (!near.ok()) return near;
    for (const auto& [r, d] : nearer) {
      Neighbourhood n = *current(rows.id(r));
      if (OfferNeighbour(n, d, k)) changed[rows.id(r)] = std::move(n);
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  out.set.reserve(changed.size());
  for (auto& [id, n] : changed) out.set.emplace_back(id, std::move(n));
  return out;
}

}  // namespace radish::index
