#include "clients/radish/stored_thumbnail.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace radish::cli {

absl::StatusOr<std::string> StoredPath(IndexClient& index,
                                       const std::string& id) {
  absl::StatusOr<v1::GetResponse> stored = index.Get(id);
  if (!stored.ok()) return stored.status();
  auto it = stored->metadata().find("path");
  if (it == stored->metadata().end()) {
    return absl::NotFoundError(absl::StrCat(id, ": ", kNoStoredPath));
  }
  return it->second;
}

absl::StatusOr<std::string> StoredThumbnailPng(ExtractorClient& extractor,
                                               IndexClient& index,
                                               const std::string& id) {
  absl::StatusOr<std::string> path = StoredPath(index, id);
  if (!path.ok()) return path.status();
  return extractor.ThumbnailPng(*path);
}

}  // namespace radish::cli
