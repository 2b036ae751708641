// Thumbnails of stored models: the file a model was ingested from (its
// payload's `path`, which `radish ingest` stores) drawn by radish-extractor.
// Used by the pages of `radish query --html` and `radish eval --html`.
#ifndef RADISH_CLIENTS_RADISH_STORED_THUMBNAIL_H_
#define RADISH_CLIENTS_RADISH_STORED_THUMBNAIL_H_

#include <string>

#include "absl/status/statusor.h"
#include "clients/radish/extractor_client.h"
#include "clients/radish/index_client.h"

namespace radish::cli {

// Why a stored model has no picture when its payload names no file.
inline constexpr char kNoStoredPath[] =
    "no stored path (ingest stores payload 'path')";

// The file model `id` was ingested from, from its payload (index.Get);
// NotFound naming the id when the payload has none.
absl::StatusOr<std::string> StoredPath(IndexClient& index,
                                       const std::string& id);

// The PNG thumbnail of model `id`'s stored file, drawn by the extractor.
absl::StatusOr<std::string> StoredThumbnailPng(ExtractorClient& extractor,
                                               IndexClient& index,
                                               const std::string& id);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_STORED_THUMBNAIL_H_
