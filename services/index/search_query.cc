#include "services/index/search_query.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "index/error_reason.h"
#include "services/index/convert.h"

namespace radish {

absl::StatusOr<SearchQuery> SearchQuery::From(const v1::SearchRequest& request,
                                              int max_k,
                                              const index::Index& index,
                                              const TagIndex& tags) {
  absl::StatusOr<index::SearchOptions> options =
      SearchOptionsFromProto(request, max_k, index.Profile());
  if (!options.ok()) return options.status();
  SearchQuery q;
  q.options_ = *std::move(options);
  q.with_payload_ = request.with_payload();
  if (request.filters_size() > 0) {
    absl::StatusOr<std::shared_ptr<const TagIndex::IdSet>> only =
        tags.Matching(request.filters());
    if (!only.ok()) return only.status();
    q.options_.only_ids = *std::move(only);
  }
  switch (request.query_case()) {
    case v1::SearchRequest::kRecord: {
      absl::StatusOr<index::Descriptor> d =
          IndexDescriptorFromProto(request.record(), "the query");
      if (!d.ok()) return d.status();
      q.poses_.push_back(*std::move(d));
      if (absl::Status s = q.AddPoses(request); !s.ok()) return s;
      return q;
    }
    case v1::SearchRequest::kId:
      if (request.id().empty()) {
        return index::WithErrorReason(
            index::ErrorReason::kInvalidId,
            absl::InvalidArgumentError("the query id is empty"));
      }
      if (request.poses_size() > 0) {
        return absl::InvalidArgumentError(
            "poses need a descriptor query; they cannot go with id");
      }
      q.id_ = request.id();
      return q;
    case v1::SearchRequest::QUERY_NOT_SET:
      if (request.poses_size() > 0) {
        if (absl::Status s = q.AddPoses(request); !s.ok()) return s;
        return q;
      }
      break;
  }
  return absl::InvalidArgumentError(
      "the request has no query; set record (a descriptor), poses, or id "
      "(a stored item)");
}

absl::Status SearchQuery::AddPoses(const v1::SearchRequest& request) {
  const size_t first = poses_.size();
  for (int i = 0; i < request.poses_size(); ++i) {
    absl::StatusOr<index::Descriptor> p = IndexDescriptorFromProto(
        request.poses(i), absl::StrCat("query pose ", first + i));
    if (!p.ok()) return p.status();
    poses_.push_back(*std::move(p));
  }
  return absl::OkStatus();
}

void SearchQuery::FillResult(const index::Index& index,
                             const index::SearchResult& result, uint32_t rank,
                             v1::SearchResult* proto) const {
  ResultToProto(result, rank, proto);
  if (!with_payload_) return;
  absl::StatusOr<index::DescriptorRecord> record = index.Get(result.id);
  if (!record.ok()) return;
  v1::MeshFacts facts;
  DecodeItemExtras(record->metadata, &facts, proto->mutable_metadata())
      .IgnoreError();
}

absl::StatusOr<std::vector<index::SearchResult>> SearchQuery::Run(
    const index::Index& index) const {
  return poses_.empty() ? index.SearchById(id_, options_)
                        : index.Search(poses_, options_);
}

}  // namespace radish
