#include "index/descriptor_record.h"

#include <cmath>
#include <optional>
#include <string>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "index/error_reason.h"

namespace radish::index {
namespace {

absl::Status CheckFinite(absl::Span<const float> v, absl::string_view what,
                         absl::string_view part) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, ": ", part, "[", i, "] is ", v[i],
                       "; descriptor values must be finite"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateId(absl::string_view id, absl::string_view what) {
  if (id.empty()) {
    return WithErrorReason(ErrorReason::kInvalidId,
                           absl::InvalidArgumentError(absl::StrCat(
                               what, " is empty (an empty id names no item)")));
  }
  if (id.size() > kMaxIdBytes) {
    return WithErrorReason(ErrorReason::kInvalidId,
                           absl::InvalidArgumentError(absl::StrCat(
                               what, " ", QuoteId(id), " has ", id.size(),
                               " bytes; the limit is ", kMaxIdBytes)));
  }
  return absl::OkStatus();
}

std::string QuoteId(absl::string_view id) {
  constexpr size_t kShown = 64;
  if (id.size() <= kShown) return absl::StrCat("'", absl::CHexEscape(id), "'");
  return absl::StrCat("'", absl::CHexEscape(id.substr(0, kShown)), "...' (",
                      id.size(), " bytes)");
}

std::string DescriptorIdentity::ToString() const {
  std::string out =
      absl::StrCat(version, " [", params, "] G=", g_size, " L=", l_size);
  if (metric != DistanceMetric::kMeanL1) {
    absl::StrAppend(&out, " metric=", DistanceMetricName(metric));
  }
  return out;
}

absl::Status ValidateDescriptor(const Descriptor& d, absl::string_view what) {
  if (d.version.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": the descriptor version is empty"));
  }
  // L may be empty (a one-component record, e.g. a baseline descriptor).
  if (d.g.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": G has no values (L has ", d.l.size(),
                     "); G must be non-empty"));
  }
  if (absl::Status s = CheckFinite(d.g, what, "G"); !s.ok()) return s;
  return CheckFinite(d.l, what, "L");
}

absl::Status CheckValueBounds(const Descriptor& d, const ValueBounds& bounds,
                              absl::string_view what) {
  const size_t n = d.g.size() + d.l.size();
  for (size_t i = 0; i < n && i < bounds.upper.size(); ++i) {
    const bool global = i < d.g.size();
    const float v = global ? d.g[i] : d.l[i - d.g.size()];
    if (v >= 0 && v <= bounds.upper[i]) continue;
    return WithErrorReason(
        ErrorReason::kValueOutOfRange,
        absl::InvalidArgumentError(absl::StrCat(
            what, ": ", global ? "G" : "L", "[", global ? i : i - d.g.size(),
            "] is ", v, ", outside [0, ", bounds.upper[i], "], the range ",
            d.version, " records hold there; no extractor produces it")));
  }
  return absl::OkStatus();
}

absl::Status CheckIdentity(const DescriptorIdentity& locked,
                           const Descriptor& d, absl::string_view what) {
  if (d.version != locked.version || d.params != locked.params) {
    return WithErrorReason(
        ErrorReason::kIdentityMismatch,
        absl::FailedPreconditionError(absl::StrCat(
            what, " has descriptor ", d.version, " [", d.params,
            "] but the index holds ", locked.version, " [", locked.params,
            "]; descriptors of different versions or parameters are never "
            "compared")));
  }
  if (d.metric != locked.metric) {
    return WithErrorReason(
        ErrorReason::kIdentityMismatch,
        absl::FailedPreconditionError(absl::StrCat(
            what, " has descriptor ", d.version, " [", d.params,
            "] compared by ", DistanceMetricName(d.metric),
            " but the index holds ", locked.version, " [", locked.params,
            "] compared by ", DistanceMetricName(locked.metric),
            "; descriptors of different metrics are never compared")));
  }
  if (d.g.size() != locked.g_size || d.l.size() != locked.l_size) {
    return absl::InvalidArgumentError(absl::StrCat(
        what, " has G=", d.g.size(), " L=", d.l.size(),
        " values but the index's descriptors have G=", locked.g_size,
        " L=", locked.l_size));
  }
  return absl::OkStatus();
}

absl::Status ValidateBatch(absl::Span<const DescriptorRecord> batch,
                           const DescriptorIdentity* locked) {
  absl::flat_hash_set<absl::string_view> seen;
  seen.reserve(batch.size());
  std::optional<DescriptorIdentity> first;
  for (size_t i = 0; i < batch.size(); ++i) {
    const DescriptorRecord& r = batch[i];
    if (absl::Status s = ValidateId(
            r.id, absl::StrCat("the id of item ", i, " of the batch"));
        !s.ok()) {
      return s;
    }
    if (!seen.insert(r.id).second) {
      return WithErrorReason(
          ErrorReason::kDuplicateId,
          absl::InvalidArgumentError(absl::StrCat(
              "id ", QuoteId(r.id), " appears more than once in one batch")));
    }
    const std::string what = absl::StrCat("item ", QuoteId(r.id));
    if (absl::Status s = ValidateDescriptor(r.descriptor, what); !s.ok()) {
      return s;
    }
    if (locked != nullptr) {
      if (absl::Status s = CheckIdentity(*locked, r.descriptor, what);
          !s.ok()) {
        return s;
      }
    } else if (!first) {
      first = r.descriptor.identity();
    } else if (absl::Status s = CheckIdentity(*first, r.descriptor, what);
               !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

}  // namespace radish::index
