// The in-memory content both stores keep: records by id, the locked
// identity, the meta entries, and the one implementation of the store
// contract's validation (store.h). Not thread-safe: the owning store locks.
#ifndef RADISH_INDEX_STORAGE_STORE_CONTENT_H_
#define RADISH_INDEX_STORAGE_STORE_CONTENT_H_

#include <memory>
#include <optional>
#include <string>

#include "absl/container/btree_map.h"
#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/storage/store.h"

namespace radish::index {

// The store contract's checks on a batch (store.h): valid records of the
// locked identity, no id twice, deletes only of ids `stored` says exist.
absl::Status ValidateWriteBatch(
    const WriteBatch& batch, const std::optional<DescriptorIdentity>& identity,
    absl::FunctionRef<bool(absl::string_view)> stored);

class StoreContent {
 public:
  // Records are shared so a snapshot can copy the map without copying floats.
  // Stored without version/params (the identity holds them once).
  using RecordMap =
      absl::btree_map<std::string, std::shared_ptr<const DescriptorRecord>,
                      std::less<>>;

  absl::Status Validate(const WriteBatch& batch) const;
  // Applies a batch that Validate accepted (or one replayed from a log).
  void Apply(std::vector<DescriptorRecord> puts,
             const std::vector<std::string>& deletes,
             std::vector<std::pair<std::string, std::string>> meta);

  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const;
  // A record with the identity filled in.
  DescriptorRecord Materialise(const DescriptorRecord& stored) const;

  const RecordMap& records() const { return records_; }
  const std::optional<DescriptorIdentity>& identity() const {
    return identity_;
  }
  const absl::btree_map<std::string, std::string, std::less<>>& meta() const {
    return meta_;
  }

 private:
  RecordMap records_;
  std::optional<DescriptorIdentity> identity_;
  absl::btree_map<std::string, std::string, std::less<>> meta_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_STORE_CONTENT_H_
