#include "services/index/tag_index.h"

#include "absl/strings/str_cat.h"
#include "services/index/convert.h"

namespace radish {
namespace {

constexpr char kUnindexedKey[] = "path";

}  // namespace

absl::Status TagIndex::Load(const index::Index& index) {
  std::string after;
  while (true) {
    absl::StatusOr<std::vector<index::DescriptorRecord>> page =
        index.List(after, 1000);
    if (!page.ok()) return page.status();
    for (const index::DescriptorRecord& record : *page) {
      if (absl::Status s = Put(record); !s.ok()) return s;
    }
    if (page->size() < 1000) return absl::OkStatus();
    after = page->back().id;
  }
}

void TagIndex::Put(
    const std::string& id,
    const google::protobuf::Map<std::string, std::string>& metadata) {
  absl::MutexLock lock(&mu_);
  RemoveLocked(id);
  std::vector<std::pair<std::string, std::string>>& pairs = of_id_[id];
  for (const auto& [key, value] : metadata) {
    if (key == kUnindexedKey) continue;
    by_key_[key][value].insert(id);
    pairs.emplace_back(key, value);
  }
  if (pairs.empty()) of_id_.erase(id);
}

absl::Status TagIndex::Put(const index::DescriptorRecord& record) {
  v1::MeshFacts facts;
  google::protobuf::Map<std::string, std::string> metadata;
  if (absl::Status s = DecodeItemExtras(record.metadata, &facts, &metadata);
      !s.ok()) {
    return s;
  }
  Put(record.id, metadata);
  return absl::OkStatus();
}

void TagIndex::Remove(const std::string& id) {
  absl::MutexLock lock(&mu_);
  RemoveLocked(id);
}

void TagIndex::RemoveLocked(const std::string& id) {
  auto it = of_id_.find(id);
  if (it == of_id_.end()) return;
  for (const auto& [key, value] : it->second) {
    auto k = by_key_.find(key);
    auto v = k->second.find(value);
    v->second.erase(id);
    if (v->second.empty()) k->second.erase(v);
    if (k->second.empty()) by_key_.erase(k);
  }
  of_id_.erase(it);
}

absl::StatusOr<std::shared_ptr<const TagIndex::IdSet>> TagIndex::Matching(
    const google::protobuf::RepeatedPtrField<v1::Filter>& filters) const {
  for (int i = 0; i < filters.size(); ++i) {
    const v1::Filter& f = filters[i];
    if (f.key().empty() || f.values().empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("filter ", i, " needs a key and at least one value"));
    }
    if (f.key() == kUnindexedKey) {
      return absl::InvalidArgumentError(
          "filters cannot use 'path' (unique to each item); search by id, "
          "or tag the items");
    }
  }
  auto result = std::make_shared<IdSet>();
  absl::MutexLock lock(&mu_);
  for (int i = 0; i < filters.size(); ++i) {
    const v1::Filter& f = filters[i];
    IdSet matching;
    if (auto k = by_key_.find(f.key()); k != by_key_.end()) {
      for (const std::string& value : f.values()) {
        if (auto v = k->second.find(value); v != k->second.end()) {
          matching.insert(v->second.begin(), v->second.end());
        }
      }
    }
    if (i == 0) {
      *result = std::move(matching);
      continue;
    }
    absl::erase_if(
        *result, [&](const std::string& id) { return !matching.contains(id); });
  }
  return result;
}

}  // namespace radish
