// What the index stores per item: an id, the descriptor (its identity and the
// G and L vectors) and opaque metadata. Plain data, independent of the
// extractor's types and of protobuf: the service converts.
#ifndef RADISH_INDEX_DESCRIPTOR_RECORD_H_
#define RADISH_INDEX_DESCRIPTOR_RECORD_H_

#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "index/distance/metric.h"

namespace radish::index {

// The identity an index is locked to (style L6): descriptors with another
// version, parameter key, metric or vector sizes are never compared.
struct DescriptorIdentity {
  std::string version;  // e.g. "radish-rd/1"
  std::string
      params;  // e.g. "bin=30,grid=3,offset=0,width=256,align=none,views=13"
  size_t g_size = 0;  // 72 for 30-degree bins
  size_t l_size = 0;  // 468 for 13 views x 36 moments
  // How records compare (metric.h); kL2 for the shape histograms' Cholesky
  // transformed vectors (docs/baselines.md).
  DistanceMetric metric = DistanceMetric::kMeanL1;

  bool operator==(const DescriptorIdentity&) const = default;
  // "radish-rd/1 [bin=30,...] G=72 L=468", for error messages and stats;
  // " metric=l2" follows for a metric other than mean L1.
  std::string ToString() const;
};

// One descriptor: spec §1.8's 540-float record without the mesh facts.
struct Descriptor {
  std::string version;
  std::string params;
  std::vector<float> g;
  std::vector<float> l;
  DistanceMetric metric = DistanceMetric::kMeanL1;

  DescriptorIdentity identity() const {
    return {version, params, g.size(), l.size(), metric};
  }
};

struct DescriptorRecord {
  std::string id;
  Descriptor descriptor;
  // Opaque bytes the index stores and returns unchanged (the service encodes
  // whatever the caller sent).
  std::string metadata;
};

// Ids are keys in files and in messages; a bound keeps both sane.
inline constexpr size_t kMaxIdBytes = 4096;

// InvalidArgument for an empty id or one of more than kMaxIdBytes; `what`
// names it in the message ("the query id", "item 3 of the batch").
absl::Status ValidateId(absl::string_view id, absl::string_view what);

// 'id' for messages: escaped, and cut to its first 64 bytes (with its
// length) when longer, so an error never carries a whole long id (gRPC
// clients refuse status messages over their metadata limit).
std::string QuoteId(absl::string_view id);

// Checks a descriptor on its own: non-empty version, non-empty G, every
// value finite. L may be empty: a one-component record (a baseline
// descriptor), whose hybrid distance is d_g / M_g (metric.h). `what` names it
// in messages ("item 'chair_3'", "query").
absl::Status ValidateDescriptor(const Descriptor& d, absl::string_view what);

// What the records of one identity can hold (IndexOptions::value_bounds):
// every value in [0, upper[i]] for entry i of [G | L].
struct ValueBounds {
  std::vector<float> upper;
};

// InvalidArgument naming the first value of `d` outside `bounds` (a
// descriptor of the bounds' size; ValidateDescriptor and CheckIdentity
// first).
absl::Status CheckValueBounds(const Descriptor& d, const ValueBounds& bounds,
                              absl::string_view what);

// Checks that `d` matches the locked identity; FailedPrecondition naming both.
absl::Status CheckIdentity(const DescriptorIdentity& locked,
                           const Descriptor& d, absl::string_view what);

// Checks a batch of records for insertion: ids non-empty and unique within the
// batch, each descriptor valid, all with one identity (and `locked`'s when
// given). Returns InvalidArgument / FailedPrecondition naming the item.
absl::Status ValidateBatch(absl::Span<const DescriptorRecord> batch,
                           const DescriptorIdentity* locked);

}  // namespace radish::index

#endif  // RADISH_INDEX_DESCRIPTOR_RECORD_H_
