// Index::Impl's searches (index_impl.h) and the context radii they rank
// with.
#include <algorithm>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "index/index_impl.h"
#include "index/search/weighting.h"

namespace radish::index {

absl::Status Index::Impl::ValidateSearch(const SearchOptions& o) const {
  if (o.k < 1 || o.k > options_.max_k) {
    return absl::InvalidArgumentError(absl::StrCat(
        "k = ", o.k, " is out of range; it must be 1..", options_.max_k));
  }
  if (o.candidate_factor < 1 ||
      o.candidate_factor > options_.max_candidate_factor) {
    return absl::InvalidArgumentError(absl::StrCat(
        "candidate_factor = ", o.candidate_factor,
        " is out of range; it must be 1..", options_.max_candidate_factor));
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
  auto radii = [&](ContextKey key, const Normalisers& m) {
    return ContextFor(view, key, m);
  };
  return Rank(RankInputs{view, group.get(), radii}, query, options);
}

absl::StatusOr<ContextRadii> Index::Impl::ComputeContextInChunks(
    ContextKey key, const std::atomic<bool>& stop) const {
  constexpr size_t kChunk = 256;
  ContextRadii out;
  out.key = key;
  out.generation = generation_.load(std::memory_order_acquire);
  std::vector<std::string> ids;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    ids.reserve(view.rows().size());
    for (size_t r = 0; r < view.rows().size(); ++r) {
      ids.emplace_back(view.rows().id(r));
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  // Chunks go to the threads in turn; each reads the backend for one chunk
  // at a time, so writers wait at most one chunk.
  const size_t chunks = (ids.size() + kChunk - 1) / kChunk;
  const size_t threads = std::clamp<size_t>(
      options_.context_threads > 0
          ? static_cast<size_t>(options_.context_threads)
          : std::max(1u, std::thread::hardware_concurrency()),
      1, std::max<size_t>(chunks, 1));
  std::vector<double> radii(ids.size(), -1);  // -1: deleted since
  std::vector<absl::Status> status(threads);
  std::atomic<size_t> next{0};
  auto work = [&](size_t t) {
    for (size_t c; (c = next.fetch_add(1)) < chunks;) {
      if (stop.load()) {
        status[t] = absl::CancelledError("the index is closing");
        return;
      }
      status[t] = backend_->Read([&](const BackendView& view) {
        const Normalisers m =
            WeightedNormalisers(view.normalisers(), key.weight_local);
        for (size_t i = c * kChunk; i < std::min(ids.size(), (c + 1) * kChunk);
             ++i) {
          std::optional<size_t> row = view.FindId(ids[i]);
          if (!row) continue;
          absl::StatusOr<double> radius = RadiusOf(view, *row, key.k, m);
          if (!radius.ok()) return radius.status();
          radii[i] = *radius;
        }
        return absl::OkStatus();
      });
      if (!status[t].ok()) return;
    }
  };
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  for (const absl::Status& st : status) {
    if (!st.ok()) return st;
  }
  out.by_id.reserve(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    if (radii[i] >= 0) out.by_id[ids[i]] = radii[i];
  }
  return out;
}

absl::StatusOr<std::shared_ptr<const ContextRadii>> Index::Impl::ContextFor(
    const BackendView& view, ContextKey key, const Normalisers& m) const {
  return context_->Get(key, generation_.load(std::memory_order_acquire),
                       view.rows().size(), [&]() {
                         return ComputeContextRadii(
                             view.rows(), key, [&](size_t row) {
                               return RadiusOf(view, row, key.k, m);
                             });
                       });
}

absl::StatusOr<double> Index::Impl::RadiusOf(const BackendView& view,
                                             size_t row, size_t k,
                                             const Normalisers& m) const {
  return ContextRadiusOf(view, PosesOf(*view.identity()).get(), row, k, m);
}

}  // namespace radish::index
