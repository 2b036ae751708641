// Conversions between the radish.v1 index messages and the index library's
// types (index/). The library knows a descriptor only by its version, its
// parameter key and its two vectors; the rest of the message (mesh facts,
// metadata) travels in the record's opaque metadata bytes, encoded here.
#ifndef RADISH_SERVICES_INDEX_CONVERT_H_
#define RADISH_SERVICES_INDEX_CONVERT_H_

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/descriptor_record.h"
#include "index/index.h"
#include "index/index_profile.h"
#include "index/search/search_options.h"
#include "radish/v1/index.pb.h"
#include "services/extractor/descriptor/record/descriptor.h"

namespace radish {

// A descriptor message as the library sees it: version, ParamsKey(params)
// (or params_key, for a kind other than the hybrid), G and L (L empty for
// those kinds). InvalidArgument (prefixed with `what`) for bad parameters or
// vector lengths that do not match them; finiteness is the library's check.
absl::StatusOr<index::Descriptor> IndexDescriptorFromProto(
    const v1::Descriptor& proto, absl::string_view what);

// An insert request as a record; `what` names the item in messages.
absl::StatusOr<index::DescriptorRecord> RecordFromInsert(
    const v1::InsertRequest& request, absl::string_view what);

// A stored record as a Get response: exact floats, the parameters parsed
// back from the key (another kind's key as params_key), the facts and
// metadata decoded from its bytes.
// DataLoss when the stored bytes do not decode.
absl::Status RecordToGetResponse(const index::DescriptorRecord& record,
                                 v1::GetResponse* response);

// The record's metadata bytes (docs/storage_format.md, "Item extras"):
//   version:u8 (1)  facts: vertices:u64 triangles:u64 total_area:f64
//   center_x:f64 center_y:f64 center_z:f64 radius:f64
//   n:u32 (key:string value:string)[n], sorted by key
// with string := len:u32 bytes, little-endian. Sorting makes the bytes a
// function of the content, whatever the map's iteration order.
std::string EncodeItemExtras(
    const v1::MeshFacts& facts,
    const google::protobuf::Map<std::string, std::string>& metadata);
absl::Status DecodeItemExtras(
    absl::string_view bytes, v1::MeshFacts* facts,
    google::protobuf::Map<std::string, std::string>* metadata);

// A search request's knobs as SearchOptions. InvalidArgument naming the
// field and its range for k = 0, k > max_k and unknown enum values; 0 in
// candidate_factor / checks keeps the library's default. weight_local 0 and
// an unset context_k take `profile`'s (the index's), context_k only where
// the search can have it (hybrid component, global normalisation).
absl::StatusOr<index::SearchOptions> SearchOptionsFromProto(
    const v1::SearchRequest& request, int max_k,
    const std::optional<index::IndexProfile>& profile);

// How `options` rank, for SearchResponse.ranking.
void RankingToProto(const index::SearchOptions& options, v1::Ranking* proto);

// `rank` is 1-based.
void ResultToProto(const index::SearchResult& result, uint32_t rank,
                   v1::SearchResult* proto);

void StatsToProto(const index::IndexStats& stats, const std::string& data_dir,
                  int max_k, v1::StatsResponse* proto);

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_CONVERT_H_
