#include "index/search/flann_prefilter.h"

#include <exception>

#include "absl/strings/str_cat.h"
#include "flann/flann.hpp"

namespace radish::index {

struct FlannPrefilter::Impl {
  std::unique_ptr<flann::Index<flann::L1<float>>> index;
};

FlannPrefilter::FlannPrefilter(const PrefilterSpec& spec,
                               std::vector<float> points, size_t dim)
    : spec_(spec),
      points_(std::move(points)),
      dim_(dim),
      n_(dim == 0 ? 0 : points_.size() / dim),
      impl_(std::make_unique<Impl>()) {}

FlannPrefilter::~FlannPrefilter() = default;

absl::StatusOr<std::unique_ptr<CandidateSource>> FlannPrefilter::Build(
    const PrefilterSpec& spec, std::vector<float> points, size_t dim) {
  if (dim == 0 || points.empty() || points.size() % dim != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("a FLANN pre-filter needs a non-empty n x ", dim,
                     " point matrix; got ", points.size(), " floats"));
  }
  std::unique_ptr<FlannPrefilter> p(
      new FlannPrefilter(spec, std::move(points), dim));
  flann::IndexParams params;
  switch (spec.kind) {
    case PrefilterSpec::Kind::kFlannKdtree:
      params = flann::KDTreeIndexParams(spec.trees);
      break;
    case PrefilterSpec::Kind::kFlannKmeans:
      params = flann::KMeansIndexParams(spec.branching, spec.iterations);
      break;
    case PrefilterSpec::Kind::kFlannHc:
      params = flann::HierarchicalClusteringIndexParams(
          spec.branching, flann::FLANN_CENTERS_RANDOM, spec.trees, spec.leaf);
      break;
    case PrefilterSpec::Kind::kExact:
      return absl::InvalidArgumentError("'exact' builds no FLANN index");
  }
  try {
    // FLANN draws its random choices from rand(); seeding makes a build
    // repeatable for a given content.
    flann::seed_random(static_cast<unsigned>(spec.seed));
    flann::Matrix<float> m(p->points_.data(), p->n_, dim);
    p->impl_->index =
        std::make_unique<flann::Index<flann::L1<float>>>(m, params);
    p->impl_->index->buildIndex();
  } catch (const std::exception& e) {
    return absl::InternalError(
        absl::StrCat("building the FLANN index failed: ", e.what()));
  }
  return std::unique_ptr<CandidateSource>(std::move(p));
}

size_t FlannPrefilter::memory_bytes() const {
  size_t flann_bytes = 0;
  if (impl_->index != nullptr) flann_bytes = impl_->index->usedMemory();
  return points_.size() * sizeof(float) + flann_bytes;
}

absl::Status FlannPrefilter::Propose(const float* scaled_query, size_t count,
                                     int checks,
                                     std::vector<uint32_t>* out) const {
  out->clear();
  count = std::min(count, n_);
  if (count == 0) return absl::OkStatus();
  std::vector<size_t> indices(count);
  std::vector<float> dists(count);
  flann::Matrix<float> q(const_cast<float*>(scaled_query), 1, dim_);
  flann::Matrix<size_t> mi(indices.data(), 1, count);
  flann::Matrix<float> md(dists.data(), 1, count);
  flann::SearchParams sp(checks > 0 ? checks : spec_.checks);
  sp.cores = 1;  // callers parallelise across queries
  int found;
  try {
    found = impl_->index->knnSearch(q, mi, md, count, sp);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("FLANN search failed: ", e.what()));
  }
  out->reserve(static_cast<size_t>(found));
  for (int i = 0; i < found; ++i) {
    // FLANN pads with -1 (as size_t) when it finds fewer than asked.
    if (indices[i] < n_) out->push_back(static_cast<uint32_t>(indices[i]));
  }
  return absl::OkStatus();
}

}  // namespace radish::index
