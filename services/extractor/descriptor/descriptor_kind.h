// Descriptor kinds: the hybrid descriptor (spec §1) and the paper's baselines
// (baselines/baseline.h) behind one interface, so that the extractor, the
// CLI and the index handle every kind the same way. A kind turns a mesh into
// a Descriptor record with its own version ("radish-rd/1", "radish-d2/1")
// and parameter key; the hybrid fills G and L, every other kind fills G
// alone (a one-component record, L empty), which the index ranks by
// d_g / M_g.
//
// Adding a descriptor: a baseline is one file and one line in
// baselines/baseline.cc (see baselines/baseline_entry.h) and is registered
// here automatically; any other kind is one file defining
// `const DescriptorKind& XKind()` and one line in BuildKinds() in
// descriptor_kind.cc.
//
// Thread-safe: kinds are immutable singletons; Describe() uses only the
// Describer it is given (one per worker thread, describe.h).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_DESCRIPTOR_KIND_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_DESCRIPTOR_KIND_H_

#include <span>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

inline constexpr std::string_view kHybridKindName = "hybrid";

class DescriptorKind {
 public:
  virtual ~DescriptorKind() = default;

  virtual std::string_view name() const = 0;     // "hybrid", "d2", ...
  virtual std::string_view version() const = 0;  // the record's version
  // Which DescriptorParams fields Describe() reads, for help and errors:
  // "all" (the hybrid), "align" (pose-dependent baselines) or "none".
  virtual std::string_view reads() const = 0;
  // False: G only, L empty (every kind but the hybrid).
  virtual bool has_local() const = 0;
  // Whether the extractor's pose variants (DescribeRequest.poses) apply.
  virtual bool supports_poses() const = 0;

  // The record of `mesh`. InvalidArgumentError for a bad mesh or params
  // (the fields reads() names are validated; the rest are ignored).
  // `describer` is the calling worker's pipeline; only the hybrid renders.
  virtual absl::StatusOr<Descriptor> Describe(Describer& describer, Mesh mesh,
                                              const DescriptorParams& params,
                                              StageTimes* times) const = 0;
};

// Every kind: the hybrid first, then the baselines in Baselines() order.
std::span<const DescriptorKind* const> DescriptorKinds();

// The kind called `name` ("" is the hybrid); nullptr for an unknown name.
const DescriptorKind* FindDescriptorKind(std::string_view name);

// FindDescriptorKind, or InvalidArgumentError naming the known kinds.
absl::StatusOr<const DescriptorKind*> DescriptorKindNamed(
    std::string_view name);

// "hybrid, d2, shell, sector, spider".
std::string DescriptorKindNames();

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_DESCRIPTOR_KIND_H_
