// One SearchRequest, checked and converted once: the library's options
// (the index profile's ranking filled in where the request leaves it) and
// the query, as a descriptor's poses or a stored id. Search and each query
// of a SearchStream run one.
#ifndef RADISH_SERVICES_INDEX_SEARCH_QUERY_H_
#define RADISH_SERVICES_INDEX_SEARCH_QUERY_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "index/index.h"
#include "index/search/search_options.h"
#include "radish/v1/index.pb.h"
#include "services/index/tag_index.h"

namespace radish {

class SearchQuery {
 public:
  // InvalidArgument naming the field for a bad k, enum, descriptor, filter
  // or a request without a query (or with poses and an id). The filters are
  // evaluated here, against `tags`.
  static absl::StatusOr<SearchQuery> From(const v1::SearchRequest& request,
                                          int max_k, const index::Index& index,
                                          const TagIndex& tags);

  // The ranked results; the library's errors as they are.
  absl::StatusOr<std::vector<index::SearchResult>> Run(
      const index::Index& index) const;

  const index::SearchOptions& options() const { return options_; }

  // Result `rank` (1-based) as a message, with its item's metadata when the
  // request asked for the payload (an item deleted since has none).
  void FillResult(const index::Index& index, const index::SearchResult& result,
                  uint32_t rank, v1::SearchResult* proto) const;

 private:
  SearchQuery() = default;
  // Appends request.poses after any record (pose 0), named as the library
  // names them ("query pose i", counting the record).
  absl::Status AddPoses(const v1::SearchRequest& request);

  index::SearchOptions options_;
  std::vector<index::Descriptor> poses_;  // the query's poses, or id_
  std::string id_;
  bool with_payload_ = false;
};

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_SEARCH_QUERY_H_
