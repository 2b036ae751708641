#include "index/context_weights.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace radish::index {
namespace {

float WeightOfRadius(double radius) {
  return static_cast<float>(1.0 /
                            std::sqrt(std::max(radius, kMinContextRadius)));
}

}  // namespace

std::shared_ptr<const ProposalWeights> ContextWeights::For(
    const BackendView& view, const ContextTable& radii) const {
  const uint64_t build = view.source_build();
  if (build == 0 || radii.by_id.empty() || radii.serial == 0) return nullptr;
  auto current = [&]() ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return current_ != nullptr && current_->source_build == build &&
           radii_serial_ == radii.serial;
  };
  {
    // Every contextual search asks; they share the lock.
    ReaderMutexLock r(&mu_);
    if (current()) return current_;
  }
  {
    MutexLock l(&mu_);
    if (current()) return current_;
    // Another search is making them: propose plainly meanwhile rather than
    // wait.
    if (making_) return nullptr;
    making_ = true;
  }
  std::vector<double> all;
  all.reserve(radii.by_id.size());
  for (const auto& [id, n] : radii.by_id) all.push_back(n.radius);
  std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
  const float absent = WeightOfRadius(all[all.size() / 2]);
  const RowSet& rows = view.rows();
  auto made = std::make_shared<const ProposalWeights>(view.MakeProposalWeights(
      [&](size_t row) {
        auto it = radii.by_id.find(rows.id(row));
        return it == radii.by_id.end() ? absent
                                       : WeightOfRadius(it->second.radius);
      },
      absent));
  MutexLock l(&mu_);
  making_ = false;
  current_ = made;
  radii_serial_ = radii.serial;
  return made;
}

}  // namespace radish::index
