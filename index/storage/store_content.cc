#include "index/storage/store_content.h"

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace radish::index {

absl::Status ValidateWriteBatch(
    const WriteBatch& batch, const std::optional<DescriptorIdentity>& identity,
    absl::FunctionRef<bool(absl::string_view)> stored) {
  if (absl::Status s = ValidateBatch(
          batch.puts, identity.has_value() ? &*identity : nullptr);
      !s.ok()) {
    return s;
  }
  absl::flat_hash_set<absl::string_view> seen;
  for (const auto& r : batch.puts) seen.insert(r.id);
  for (const auto& id : batch.deletes) {
    if (!seen.insert(id).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("id '", id, "' appears more than once in one batch"));
    }
    if (!stored(id)) {
      return absl::NotFoundError(
          absl::StrCat("cannot delete '", id, "': no such id"));
    }
  }
  return absl::OkStatus();
}

absl::Status StoreContent::Validate(const WriteBatch& batch) const {
  return ValidateWriteBatch(batch, identity_, [this](absl::string_view id) {
    return records_.find(id) != records_.end();
  });
}

void StoreContent::Apply(
    std::vector<DescriptorRecord> puts, const std::vector<std::string>& deletes,
    std::vector<std::pair<std::string, std::string>> meta) {
  if (!identity_ && !puts.empty()) {
    identity_ = puts.front().descriptor.identity();
  }
  for (auto& r : puts) {
    r.descriptor.version.clear();
    r.descriptor.params.clear();
    std::string id = r.id;
    records_.insert_or_assign(
        std::move(id), std::make_shared<const DescriptorRecord>(std::move(r)));
  }
  for (const auto& id : deletes) {
    auto it = records_.find(id);
    if (it != records_.end()) records_.erase(it);
  }
  for (auto& [k, v] : meta) meta_.insert_or_assign(std::move(k), std::move(v));
}

DescriptorRecord StoreContent::Materialise(
    const DescriptorRecord& stored) const {
  DescriptorRecord r = stored;
  if (identity_) {
    r.descriptor.version = identity_->version;
    r.descriptor.params = identity_->params;
    r.descriptor.metric = identity_->metric;
  }
  return r;
}

absl::StatusOr<DescriptorRecord> StoreContent::Get(absl::string_view id) const {
  auto it = records_.find(id);
  if (it == records_.end()) {
    return absl::NotFoundError(absl::StrCat("no item with id '", id, "'"));
  }
  return Materialise(*it->second);
}

}  // namespace radish::index
