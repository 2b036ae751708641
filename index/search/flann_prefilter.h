// FlannPrefilter: a CandidateSource over a FLANN index with the L1 distance.
// It owns the point buffer FLANN points into and never calls addPoints, so
// concurrent Propose() calls only read (see candidate_source.h). FLANN's
// exceptions are caught here and returned as statuses.
#ifndef RADISH_INDEX_SEARCH_FLANN_PREFILTER_H_
#define RADISH_INDEX_SEARCH_FLANN_PREFILTER_H_

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "index/search/candidate_source.h"
#include "index/search/factory.h"

namespace radish::index {

class FlannPrefilter final : public CandidateSource {
 public:
  static absl::StatusOr<std::unique_ptr<CandidateSource>> Build(
      const PrefilterSpec& spec, std::vector<float> points, size_t dim);
  ~FlannPrefilter() override;

  std::string Spec() const override { return spec_.ToString(); }
  size_t size() const override { return n_; }
  size_t memory_bytes() const override;
  absl::Status Propose(const float* scaled_query, size_t count, int checks,
                       std::vector<uint32_t>* out) const override;

 private:
  struct Impl;
  FlannPrefilter(const PrefilterSpec& spec, std::vector<float> points,
                 size_t dim);

  PrefilterSpec spec_;
  std::vector<float> points_;  // n_ x dim_, FLANN reads it in place
  size_t dim_;
  size_t n_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_FLANN_PREFILTER_H_
