// What `radish query --html` needs beyond what it prints: the queries and
// their hits as they arrive (QueryPageRecorder), then each one's thumbnail
// from radish-extractor (AddThumbnails), then the page (WriteQueryPage,
// html/query_page.h). Hits are drawn from their stored payload's `path`
// (ingest stores it), a --id query from its own stored path.
#ifndef RADISH_CLIENTS_RADISH_QUERY_PAGE_RECORDER_H_
#define RADISH_CLIENTS_RADISH_QUERY_PAGE_RECORDER_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "clients/radish/extractor_client.h"
#include "clients/radish/html/query_page.h"
#include "clients/radish/index_client.h"
#include "radish/v1/index.pb.h"

namespace radish::cli {

// Not thread-safe: the thread that prints the results records them.
class QueryPageRecorder {
 public:
  void Ranking(const std::string& line) { page_.ranking = line; }
  // Starts the next query's section: a mesh file, or a stored id.
  void Query(const std::string& name, const std::string& mesh_path,
             const std::string& stored_id);
  void Result(const v1::SearchResult& result);
  void Refused(const std::string& message);

  // Asks the extractor for every picture: the query's mesh (for a stored id,
  // the file its payload names, found with `index.Get`), each hit's stored
  // path. A picture that cannot be had says why instead; each file is drawn
  // once however often it appears.
  void AddThumbnails(ExtractorClient& extractor, IndexClient& index);

  const QueryPage& page() const { return page_; }
  // Pictures drawn, and those that could not be (placeholders).
  int thumbnails() const { return thumbnails_; }
  int missing() const { return missing_; }

 private:
  struct Source {
    std::string mesh_path;
    std::string stored_id;
  };
  QueryPage page_;
  std::vector<Source> sources_;  // one a section
  int thumbnails_ = 0;
  int missing_ = 0;
};

// Writes the page to `path`; InternalError naming the path when it cannot.
absl::Status WriteQueryPage(const QueryPage& page, const std::string& path);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_QUERY_PAGE_RECORDER_H_
