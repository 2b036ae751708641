#include "services/index/record_bounds.h"

#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/record/value_bounds.h"

namespace radish {

std::optional<index::ValueBounds> RecordBounds(
    const index::DescriptorIdentity& identity) {
  if (identity.version != kDescriptorVersion) return std::nullopt;
  absl::StatusOr<DescriptorParams> params = ParseParamsKey(identity.params);
  if (!params.ok()) return std::nullopt;
  absl::StatusOr<RecordValueBounds> bounds = HybridValueBounds(*params);
  if (!bounds.ok()) return std::nullopt;
  index::ValueBounds out;
  out.upper = std::move(bounds->global_max);
  out.upper.insert(out.upper.end(), bounds->local_max.begin(),
                   bounds->local_max.end());
  return out;
}

}  // namespace radish
