#include "clients/radish/query_page_recorder.h"

#include <fstream>
#include <map>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "clients/radish/stored_thumbnail.h"

namespace radish::cli {

void QueryPageRecorder::Query(const std::string& name,
                              const std::string& mesh_path,
                              const std::string& stored_id) {
  QueryPageSection section;
  section.query = stored_id.empty() ? name : absl::StrCat("--id ", stored_id);
  page_.sections.push_back(std::move(section));
  sources_.push_back({mesh_path, stored_id});
}

void QueryPageRecorder::Result(const v1::SearchResult& result) {
  if (page_.sections.empty()) return;  // a result before any query: none
  QueryPageHit hit;
  hit.rank = result.rank();
  hit.id = result.id();
  hit.distance = result.distance();
  hit.d_global = result.d_global();
  hit.d_local = result.d_local();
  if (auto it = result.metadata().find("path"); it != result.metadata().end()) {
    hit.path = it->second;
  }
  page_.sections.back().hits.push_back(std::move(hit));
}

void QueryPageRecorder::Refused(const std::string& message) {
  if (!page_.sections.empty()) page_.sections.back().error = message;
}

void QueryPageRecorder::AddThumbnails(ExtractorClient& extractor,
                                      IndexClient& index) {
  std::map<std::string, PagePicture> drawn;  // by path
  auto draw = [&](const std::string& path) -> PagePicture {
    auto it = drawn.find(path);
    if (it == drawn.end()) {
      PagePicture picture;
      absl::StatusOr<std::string> png = extractor.ThumbnailPng(path);
      if (png.ok()) {
        picture.png = *std::move(png);
      } else {
        picture.missing = std::string(png.status().message());
      }
      it = drawn.emplace(path, std::move(picture)).first;
    }
    return it->second;
  };
  auto count = [this](const PagePicture& p) {
    ++(p.png.empty() ? missing_ : thumbnails_);
  };
  for (size_t i = 0; i < page_.sections.size(); ++i) {
    QueryPageSection& section = page_.sections[i];
    const Source& source = sources_[i];
    if (!source.mesh_path.empty()) {
      section.picture = draw(source.mesh_path);
    } else {
      absl::StatusOr<std::string> path = StoredPath(index, source.stored_id);
      if (path.ok()) {
        section.picture = draw(*path);
      } else {
        section.picture.missing = std::string(path.status().message());
      }
    }
    count(section.picture);
    for (QueryPageHit& hit : section.hits) {
      if (hit.path.empty()) {
        hit.picture.missing = kNoStoredPath;
      } else {
        hit.picture = draw(hit.path);
      }
      count(hit.picture);
    }
  }
}

absl::Status WriteQueryPage(const QueryPage& page, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const std::string html = QueryPageHtml(page);
  out.write(html.data(), static_cast<std::streamsize>(html.size()));
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

}  // namespace radish::cli
