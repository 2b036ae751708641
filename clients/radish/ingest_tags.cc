#include "clients/radish/ingest_tags.h"

#include <filesystem>
#include <fstream>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "nlohmann/json.hpp"

namespace radish::cli {
namespace {

absl::Status CheckKey(absl::string_view key, absl::string_view where) {
  if (key.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": a tag needs a key"));
  }
  for (const char* reserved : {"path", "format", "bytes"}) {
    if (key == reserved) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, ": '", key, "' is set by ingest itself; choose another key"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::map<std::string, Tags>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  std::map<std::string, Tags> out;
  for (int n = 1; std::getline(in, line); ++n) {
    absl::string_view l = absl::StripTrailingAsciiWhitespace(line);
    if (l.empty()) continue;
    std::vector<std::string> cells;
    for (absl::string_view c : absl::StrSplit(l, ',')) {
      cells.emplace_back(absl::StripAsciiWhitespace(c));
    }
    const std::string where = absl::StrCat(path, " line ", n);
    if (header.empty()) {
      if (cells.size() < 2 || cells[0] != "id") {
        return absl::InvalidArgumentError(absl::StrCat(
            where, ": the header must be id,key... (e.g. id,class,source)"));
      }
      for (size_t i = 1; i < cells.size(); ++i) {
        if (absl::Status s = CheckKey(cells[i], where); !s.ok()) return s;
      }
      header = std::move(cells);
      continue;
    }
    if (cells.size() != header.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " has ", cells.size(), " cells; the header has ",
                       header.size()));
    }
    Tags& tags = out[cells[0]];
    for (size_t i = 1; i < cells.size(); ++i) {
      if (!cells[i].empty()) tags[header[i]] = cells[i];
    }
  }
  if (header.empty()) {
    return absl::InvalidArgumentError(path + " is empty: no header id,key...");
  }
  return out;
}

absl::StatusOr<std::map<std::string, Tags>> ReadJson(const std::string& path) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, " is not a JSON object of ids: {\"id\": {\"key\": \"value\"}}"));
  }
  std::map<std::string, Tags> out;
  for (const auto& [id, tags] : j.items()) {
    if (!tags.is_object()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": the tags of '", id, "' are not an object"));
    }
    for (const auto& [key, value] : tags.items()) {
      if (absl::Status s = CheckKey(key, path); !s.ok()) return s;
      if (!value.is_string()) {
        return absl::InvalidArgumentError(absl::StrCat(
            path, ": tag '", key, "' of '", id, "' is not a string"));
      }
      out[id][key] = value.get<std::string>();
    }
  }
  return out;
}

}  // namespace

absl::StatusOr<Tags> ParseTagFlags(const std::vector<std::string>& flags) {
  Tags tags;
  for (const std::string& flag : flags) {
    const size_t eq = flag.find('=');
    if (eq == std::string::npos) {
      return absl::InvalidArgumentError(
          absl::StrCat("--tag '", flag, "' is not key=value"));
    }
    const std::string key = flag.substr(0, eq);
    if (absl::Status s = CheckKey(key, "--tag"); !s.ok()) return s;
    tags[key] = flag.substr(eq + 1);
  }
  return tags;
}

absl::StatusOr<std::map<std::string, Tags>> ReadTagsFile(
    const std::string& path) {
  if (!std::ifstream(path)) {
    return absl::InvalidArgumentError("--tags: cannot read " + path);
  }
  const std::string ext =
      absl::AsciiStrToLower(std::filesystem::path(path).extension().string());
  if (ext == ".csv") return ReadCsv(path);
  if (ext == ".json") return ReadJson(path);
  return absl::InvalidArgumentError(
      absl::StrCat("--tags ", path, ": a .csv or .json file, please"));
}

void AttachPayloads(const Tags& common,
                    const std::map<std::string, Tags>& by_id,
                    std::vector<IngestItem>* items) {
  for (IngestItem& item : *items) {
    std::string ext = std::filesystem::path(item.path).extension().string();
    if (!ext.empty() && ext.front() == '.') ext.erase(0, 1);
    item.metadata["format"] = absl::AsciiStrToLower(ext);
    std::error_code ec;
    const uintmax_t bytes = std::filesystem::file_size(item.path, ec);
    if (!ec) item.metadata["bytes"] = std::to_string(bytes);
    for (const auto& [k, v] : common) item.metadata[k] = v;
    if (auto it = by_id.find(item.id); it != by_id.end()) {
      for (const auto& [k, v] : it->second) item.metadata[k] = v;
    }
  }
}

}  // namespace radish::cli
