// TagIndex: which stored items carry which metadata values, for Search's
// filters (SearchRequest.filters): key -> value -> ids. The index library
// keeps metadata as opaque bytes (the item extras); the service decodes
// them and keeps this beside the index, loaded at start and updated by
// every committed insert and delete. A search may miss an item for the
// moment between its commit and its Put.
//
// Every key is indexed except "path", whose values are unique per item
// (an id names an item more cheaply). Thread-safe.
#ifndef RADISH_SERVICES_INDEX_TAG_INDEX_H_
#define RADISH_SERVICES_INDEX_TAG_INDEX_H_

#include <google/protobuf/map.h>
#include <google/protobuf/repeated_ptr_field.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "index/descriptor_record.h"
#include "index/index.h"
#include "radish/v1/index.pb.h"

namespace radish {

class TagIndex {
 public:
  using IdSet = absl::flat_hash_set<std::string>;

  // Every stored item's metadata, a page of the index's List at a time.
  absl::Status Load(const index::Index& index);
  // The item's metadata, replacing what it had (an upsert).
  void Put(const std::string& id,
           const google::protobuf::Map<std::string, std::string>& metadata)
      ABSL_LOCKS_EXCLUDED(mu_);
  // As Put, from the record's stored extras; DataLoss if they do not decode.
  absl::Status Put(const index::DescriptorRecord& record)
      ABSL_LOCKS_EXCLUDED(mu_);
  void Remove(const std::string& id) ABSL_LOCKS_EXCLUDED(mu_);

  // The ids matching every filter; InvalidArgument naming a filter without
  // a key or without values, or one on "path".
  absl::StatusOr<std::shared_ptr<const IdSet>> Matching(
      const google::protobuf::RepeatedPtrField<v1::Filter>& filters) const
      ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void RemoveLocked(const std::string& id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  mutable absl::Mutex mu_;
  absl::flat_hash_map<std::string, absl::flat_hash_map<std::string, IdSet>>
      by_key_ ABSL_GUARDED_BY(mu_);
  // Each id's indexed (key, value) pairs, to undo them.
  absl::flat_hash_map<std::string,
                      std::vector<std::pair<std::string, std::string>>>
      of_id_ ABSL_GUARDED_BY(mu_);
};

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_TAG_INDEX_H_
