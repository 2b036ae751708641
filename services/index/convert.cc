#include "services/index/convert.h"

#include <algorithm>
#include <cstring>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/common/descriptor_convert.h"
#include "services/index/record_profile.h"

namespace radish {
namespace {

constexpr uint8_t kExtrasVersion = 1;

template <typename T>
void PutFixed(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));  // little-endian
}

void PutString(std::string* out, absl::string_view s) {
  PutFixed<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out->append(s.data(), s.size());
}

// A bounds-checked reader over the extras bytes.
class Reader {
 public:
  explicit Reader(absl::string_view in) : in_(in) {}
  template <typename T>
  bool Fixed(T* v) {
    if (in_.size() < sizeof(T)) return false;
    std::memcpy(v, in_.data(), sizeof(T));
    in_.remove_prefix(sizeof(T));
    return true;
  }
  bool String(std::string* s) {
    uint32_t n;
    if (!Fixed(&n) || in_.size() < n) return false;
    s->assign(in_.data(), n);
    in_.remove_prefix(n);
    return true;
  }
  bool done() const { return in_.empty(); }

 private:
  absl::string_view in_;
};

absl::StatusOr<index::Normalisation> NormalisationFromProto(
    v1::Normalisation n) {
  switch (n) {
    case v1::NORMALISATION_UNSPECIFIED:
    case v1::NORMALISATION_GLOBAL:
      return index::Normalisation::kGlobal;
    case v1::NORMALISATION_PER_QUERY:
      return index::Normalisation::kPerQuery;
    default:
      return absl::InvalidArgumentError(absl::StrCat(
          "normalisation is ", static_cast<int>(n),
          "; it must be NORMALISATION_GLOBAL or NORMALISATION_PER_QUERY"));
  }
}

absl::StatusOr<index::Component> ComponentFromProto(v1::Component c) {
  switch (c) {
    case v1::COMPONENT_UNSPECIFIED:
    case v1::COMPONENT_HYBRID:
      return index::Component::kHybrid;
    case v1::COMPONENT_GLOBAL:
      return index::Component::kGlobal;
    case v1::COMPONENT_LOCAL:
      return index::Component::kLocal;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("component is ", static_cast<int>(c),
                       "; it must be COMPONENT_HYBRID, COMPONENT_GLOBAL or "
                       "COMPONENT_LOCAL"));
  }
}

std::string RecoveryText(const index::RecoveryReport& r) {
  std::string out = absl::StrCat(r.snapshot_loaded ? "snapshot loaded, " : "",
                                 r.batches_replayed, " log batches replayed");
  if (r.tail_dropped) {
    absl::StrAppend(&out, "; dropped a torn tail of ", r.tail_dropped_bytes,
                    " bytes at byte ", r.tail_offset, " of ", r.tail_file, " (",
                    r.tail_reason, ")");
  }
  return out;
}

}  // namespace

absl::StatusOr<index::Descriptor> IndexDescriptorFromProto(
    const v1::Descriptor& proto, absl::string_view what) {
  absl::StatusOr<Descriptor> d = DescriptorFromProto(proto);
  if (!d.ok()) {
    return absl::Status(d.status().code(),
                        absl::StrCat(what, ": ", d.status().message()));
  }
  index::Descriptor out;
  out.version = std::move(d->version);
  out.params =
      d->params_key.empty() ? ParamsKey(d->params) : std::move(d->params_key);
  out.g = std::move(d->global);
  out.l = std::move(d->local);
  out.metric = d->metric == DescriptorMetric::kL2
                   ? index::DistanceMetric::kL2
                   : index::DistanceMetric::kMeanL1;
  return out;
}

absl::StatusOr<index::DescriptorRecord> RecordFromInsert(
    const v1::InsertRequest& request, absl::string_view what) {
  if (!request.has_record()) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " has no record (the descriptor)"));
  }
  absl::StatusOr<index::Descriptor> d =
      IndexDescriptorFromProto(request.record(), what);
  if (!d.ok()) return d.status();
  index::DescriptorRecord r;
  r.id = request.id();
  r.descriptor = *std::move(d);
  r.metadata = EncodeItemExtras(request.record().facts(), request.metadata());
  return r;
}

absl::Status RecordToGetResponse(const index::DescriptorRecord& record,
                                 v1::GetResponse* response) {
  response->set_id(record.id);
  v1::Descriptor* d = response->mutable_record();
  d->set_version(record.descriptor.version);
  if (record.descriptor.version == kDescriptorVersion) {
    absl::StatusOr<DescriptorParams> params =
        ParseParamsKey(record.descriptor.params);
    if (!params.ok()) {
      return absl::DataLossError(absl::StrCat(
          "item ", index::QuoteId(record.id), ": ", params.status().message()));
    }
    ParamsToProto(*params, d->mutable_params());
  } else {
    // Another descriptor kind: its key goes back as it came.
    d->set_params_key(record.descriptor.params);
  }
  d->mutable_global()->Assign(record.descriptor.g.begin(),
                              record.descriptor.g.end());
  d->mutable_local()->Assign(record.descriptor.l.begin(),
                             record.descriptor.l.end());
  if (record.descriptor.metric == index::DistanceMetric::kL2) {
    d->set_metric(v1::METRIC_L2);
  }
  if (absl::Status s = DecodeItemExtras(record.metadata, d->mutable_facts(),
                                        response->mutable_metadata());
      !s.ok()) {
    return absl::DataLossError(
        absl::StrCat("item ", index::QuoteId(record.id), ": ", s.message()));
  }
  return absl::OkStatus();
}

std::string EncodeItemExtras(
    const v1::MeshFacts& facts,
    const google::protobuf::Map<std::string, std::string>& metadata) {
  std::string out;
  PutFixed<uint8_t>(&out, kExtrasVersion);
  PutFixed<uint64_t>(&out, facts.vertices());
  PutFixed<uint64_t>(&out, facts.triangles());
  PutFixed<double>(&out, facts.total_area());
  PutFixed<double>(&out, facts.bounding_ball().center_x());
  PutFixed<double>(&out, facts.bounding_ball().center_y());
  PutFixed<double>(&out, facts.bounding_ball().center_z());
  PutFixed<double>(&out, facts.bounding_ball().radius());
  std::vector<std::pair<absl::string_view, absl::string_view>> entries(
      metadata.begin(), metadata.end());
  std::sort(entries.begin(), entries.end());
  PutFixed<uint32_t>(&out, static_cast<uint32_t>(entries.size()));
  for (const auto& [k, v] : entries) {
    PutString(&out, k);
    PutString(&out, v);
  }
  return out;
}

absl::Status DecodeItemExtras(
    absl::string_view bytes, v1::MeshFacts* facts,
    google::protobuf::Map<std::string, std::string>* metadata) {
  Reader r(bytes);
  uint8_t version;
  if (!r.Fixed(&version) || version != kExtrasVersion) {
    return absl::DataLossError(
        "the stored item extras have an unknown version");
  }
  uint64_t vertices, triangles;
  double area, cx, cy, cz, radius;
  uint32_t n;
  if (!r.Fixed(&vertices) || !r.Fixed(&triangles) || !r.Fixed(&area) ||
      !r.Fixed(&cx) || !r.Fixed(&cy) || !r.Fixed(&cz) || !r.Fixed(&radius) ||
      !r.Fixed(&n) || n > bytes.size()) {
    return absl::DataLossError("the stored item extras are truncated");
  }
  facts->set_vertices(vertices);
  facts->set_triangles(triangles);
  facts->set_total_area(area);
  v1::Ball* ball = facts->mutable_bounding_ball();
  ball->set_center_x(cx);
  ball->set_center_y(cy);
  ball->set_center_z(cz);
  ball->set_radius(radius);
  for (uint32_t i = 0; i < n; ++i) {
    std::string k, v;
    if (!r.String(&k) || !r.String(&v)) {
      return absl::DataLossError("the stored item metadata are truncated");
    }
    (*metadata)[std::move(k)] = std::move(v);
  }
  if (!r.done()) {
    return absl::DataLossError("the stored item extras have trailing bytes");
  }
  return absl::OkStatus();
}

absl::StatusOr<index::SearchOptions> SearchOptionsFromProto(
    const v1::SearchRequest& request, int max_k,
    const std::optional<index::IndexProfile>& profile) {
  if (request.k() == 0 || request.k() > static_cast<uint32_t>(max_k)) {
    return absl::InvalidArgumentError(
        absl::StrCat("k = ", request.k(), " is out of range; it must be 1..",
                     max_k, " (the server's --max_k)"));
  }
  index::SearchOptions o;
  o.k = static_cast<int>(request.k());
  absl::StatusOr<index::Normalisation> n =
      NormalisationFromProto(request.normalisation());
  if (!n.ok()) return n.status();
  o.normalisation = *n;
  absl::StatusOr<index::Component> c = ComponentFromProto(request.component());
  if (!c.ok()) return c.status();
  o.component = *c;
  o.exact = request.exact();
  // uint32 values above INT_MAX saturate so the library's range check
  // names them instead of seeing a negative number.
  constexpr uint32_t kIntMax = 0x7fffffff;
  if (request.candidate_factor() != 0) {
    o.candidate_factor =
        static_cast<int>(std::min(request.candidate_factor(), kIntMax));
  }
  o.checks = static_cast<int>(std::min(request.checks(), kIntMax));
  // 0 is proto3's unset; the library names any other bad value.
  if (request.weight_local() != 0) {
    o.weight_local = request.weight_local();
  } else if (profile) {
    o.weight_local = profile->weight_local;
  }
  if (request.has_context_k()) {
    o.context_k = static_cast<int>(std::min(request.context_k(), kIntMax));
  } else if (profile && o.component == index::Component::kHybrid &&
             o.normalisation == index::Normalisation::kGlobal) {
    o.context_k = profile->context_k;
  }
  return o;
}

void RankingToProto(const index::SearchOptions& options, v1::Ranking* proto) {
  switch (options.component) {
    case index::Component::kHybrid:
      proto->set_component(v1::COMPONENT_HYBRID);
      break;
    case index::Component::kGlobal:
      proto->set_component(v1::COMPONENT_GLOBAL);
      break;
    case index::Component::kLocal:
      proto->set_component(v1::COMPONENT_LOCAL);
      break;
  }
  proto->set_normalisation(options.normalisation ==
                                   index::Normalisation::kPerQuery
                               ? v1::NORMALISATION_PER_QUERY
                               : v1::NORMALISATION_GLOBAL);
  proto->set_weight_local(options.weight_local);
  proto->set_context_k(static_cast<uint32_t>(options.context_k));
}

void ResultToProto(const index::SearchResult& result, uint32_t rank,
                   v1::SearchResult* proto) {
  proto->set_rank(rank);
  proto->set_id(result.id);
  proto->set_distance(result.d);
  proto->set_d_global(result.d_g);
  proto->set_d_local(result.d_l);
}

void StatsToProto(const index::IndexStats& stats, const std::string& data_dir,
                  int max_k, v1::StatsResponse* proto) {
  proto->set_count(stats.count);
  if (stats.identity) {
    proto->set_descriptor_version(stats.identity->version);
    proto->set_params_key(stats.identity->params);
    absl::StatusOr<DescriptorParams> p = ParseParamsKey(stats.identity->params);
    // A key this build cannot parse still shows as params_key.
    if (p.ok()) ParamsToProto(*p, proto->mutable_params());
    // Without an identity there are no normalisers (the struct's 1s are
    // placeholders), so they stay 0.
    proto->set_max_global(stats.normalisers.m_g);
    proto->set_max_local(stats.normalisers.m_l);
  }
  proto->set_normalisers_approximate(stats.normaliser_approximate);
  proto->set_normalisers_stale(stats.normaliser_stale);
  proto->set_prefilter(stats.backend.prefilter);
  proto->set_prefilter_items(stats.backend.prefilter_items);
  proto->set_pending_items(stats.backend.pending_items);
  proto->set_context_radii(stats.context_radii);
  proto->set_context_pending_writes(stats.context_pending_writes);
  proto->set_context_recomputing(stats.context_recomputing);
  proto->set_context_normalisers_differ(stats.context_normalisers_differ);
  proto->set_context_recomputations(stats.context_recomputations);
  proto->set_context_last_recompute_seconds(
      stats.context_last_recompute_seconds);
  proto->set_memory_bytes(stats.backend.memory_bytes);
  proto->set_data_dir(data_dir);
  proto->set_log_bytes(stats.backend.store.log_bytes);
  proto->set_snapshot_bytes(stats.backend.store.snapshot_bytes);
  proto->set_max_k(static_cast<uint32_t>(max_k));
  std::string recovery = RecoveryText(stats.backend.store.recovery);
  if (stats.interrupted_load_finished) {
    absl::StrAppend(&recovery, "; finished an interrupted bulk load");
  }
  proto->set_recovery(recovery);
  proto->set_bulk_loading(stats.bulk_loading);
  proto->set_bulk_loaded(stats.bulk_loaded);
  if (stats.profile)
    IndexProfileToProto(*stats.profile, proto->mutable_profile());
}

}  // namespace radish
