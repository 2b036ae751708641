#include "services/index/import_reactor.h"

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "services/common/status_to_grpc.h"
#include "services/index/convert.h"

namespace radish {

ImportReactor::ImportReactor(grpc::CallbackServerContext* context,
                             index::Index* index, WorkerPool* pool,
                             TagIndex* tags, v1::ImportResponse* response,
                             Options options,
                             absl::StatusOr<CallGate::Ticket> admitted)
    : context_(context),
      index_(index),
      pool_(pool),
      tags_(tags),
      response_(response),
      options_(options) {
  if (!admitted.ok()) {
    Finish(ToGrpcStatus(admitted.status()));
    return;
  }
  ticket_.emplace(*std::move(admitted));
  StartRead(&request_);
}

void ImportReactor::OnReadDone(bool ok) {
  // The rest runs on a worker: converting the items, starting the load
  // (which waits for a write in progress) and storing a batch.
  absl::Status queued =
      pool_->Submit([this, ok] { Continue(ok); }, /*bypass_limit=*/true);
  if (!queued.ok()) Commit(queued);
}

void ImportReactor::Continue(bool ok) {
  // !ok: the end of the stream, or the client left. Either way what is left
  // is stored and the load committed (a cancelled import keeps its batches).
  absl::Status s = ok ? Take(request_) : absl::OkStatus();
  if (s.ok() && (!ok || batch_.size() >= options_.batch_items)) {
    s = StoreBatch();
  }
  if (!s.ok() || !ok) {
    Commit(s.ok() && context_->IsCancelled()
               ? absl::CancelledError(
                     "the client cancelled the import; what was stored is "
                     "kept")
               : s);
    return;
  }
  StartRead(&request_);
}

absl::Status ImportReactor::Take(v1::ImportRequest& request) {
  if (first_) {
    first_ = false;
    absl::StatusOr<std::unique_ptr<index::BulkLoad>> load =
        index_->StartBulkLoad(
            index::BulkLoadOptions{.upsert = request.upsert()});
    if (!load.ok()) return load.status();
    load_ = *std::move(load);
  }
  for (v1::InsertRequest& item : *request.mutable_items()) {
    const std::string what = absl::StrCat("item ", index::QuoteId(item.id()));
    absl::Status s = index::ValidateId(item.id(), "an item's id");
    absl::StatusOr<index::DescriptorRecord> record;
    if (s.ok()) {
      record = RecordFromInsert(item, what);
      s = record.status();
    }
    if (s.ok()) s = index::ValidateDescriptor(record->descriptor, what);
    if (!s.ok()) {
      Refuse(item.id(), s);
      continue;
    }
    batch_.push_back(*std::move(record));
  }
  return absl::OkStatus();
}

void ImportReactor::Refuse(const std::string& id, const absl::Status& status) {
  response_->set_refused(response_->refused() + 1);
  if (static_cast<size_t>(response_->errors_size()) >= options_.max_errors) {
    return;
  }
  v1::InsertResponse* error = response_->add_errors();
  error->set_id(id);
  ToItemError(status, error->mutable_error());
}

absl::Status ImportReactor::StoreBatch() {
  if (batch_.empty()) return absl::OkStatus();
  // The metadata of what is stored, for the tag index.
  std::vector<index::DescriptorRecord> tags;
  tags.reserve(batch_.size());
  for (const index::DescriptorRecord& r : batch_) {
    index::DescriptorRecord& t = tags.emplace_back();
    t.id = r.id;
    t.metadata = r.metadata;
  }
  absl::StatusOr<std::vector<index::RefusedRecord>> refused =
      load_->Add(std::move(batch_));
  batch_.clear();
  if (!refused.ok()) return refused.status();
  absl::flat_hash_set<std::string> refused_ids;
  for (const index::RefusedRecord& r : *refused) {
    refused_ids.insert(r.id);
    Refuse(r.id, r.status);
  }
  for (const index::DescriptorRecord& r : tags) {
    // Decodes what RecordFromInsert encoded.
    if (!refused_ids.contains(r.id)) tags_->Put(r).IgnoreError();
  }
  response_->set_stored(load_->stored());
  return absl::OkStatus();
}

void ImportReactor::Commit(absl::Status status) {
  if (load_ != nullptr) {
    absl::Status committed = load_->Commit();
    if (status.ok()) status = committed;
    load_.reset();
  }
  Finish(ToGrpcStatus(status));
}

}  // namespace radish
