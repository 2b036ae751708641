// The page `radish query --html` writes: one self-contained HTML file (images
// as data: URIs, inline CSS, no scripts) with a section per query: the
// query's thumbnail, then its hits as a grid of thumbnails with rank, id and
// distance. Plain data in, text out: no gRPC, no files.
#ifndef RADISH_CLIENTS_RADISH_HTML_QUERY_PAGE_H_
#define RADISH_CLIENTS_RADISH_HTML_QUERY_PAGE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace radish::cli {

// A thumbnail, or why there is none (the page shows a box saying so).
struct PagePicture {
  std::string png;      // PNG bytes; empty: none
  std::string missing;  // why not, e.g. "m12.obj: no such file"
};

struct QueryPageHit {
  uint32_t rank = 0;
  std::string id;
  double distance = 0;
  double d_global = 0;
  double d_local = 0;
  std::string path;  // the stored payload's path, shown on hover; may be ""
  PagePicture picture;
};

struct QueryPageSection {
  std::string query;  // the query's name: its mesh file or "--id ID"
  PagePicture picture;
  std::string error;  // the services refused the query: no hits
  std::vector<QueryPageHit> hits;
};

struct QueryPage {
  std::string title = "radish query";
  std::string ranking;  // how the index ranked (DescribeRanking); may be ""
  std::vector<QueryPageSection> sections;
};

// The whole page, <!doctype html> to </html>. Every text is escaped.
std::string QueryPageHtml(const QueryPage& page);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_HTML_QUERY_PAGE_H_
