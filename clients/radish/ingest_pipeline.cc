#include "clients/radish/ingest_pipeline.h"

#include <algorithm>
#include <filesystem>
#include <thread>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "clients/radish/profile.h"
#include "services/common/status_to_grpc.h"

namespace radish::cli {

IngestPipeline::IngestPipeline(ExtractorClient* extractor, IndexClient* index,
                               const std::vector<IngestItem>* items,
                               std::vector<size_t> todo, IngestReport* report,
                               IngestPipelineOptions options)
    : extractor_(extractor),
      items_(*items),
      todo_(std::move(todo)),
      report_(report),
      options_(std::move(options)),
      describe_(extractor->OpenDescribeStream(options_.stream_deadline)),
      insert_(index->OpenInsert(options_.stream_deadline)) {
  for (size_t i : todo_) index_of_id_[items_[i].id] = i;
}

bool IngestPipeline::Interrupted() const {
  return options_.interrupted != nullptr && options_.interrupted->load();
}

IngestPipeline::Outcome IngestPipeline::Run() {
  std::thread feeder(&IngestPipeline::Feed, this);
  std::thread describer(&IngestPipeline::Describe, this);
  Acknowledge();
  // Finish the Insert stream only once nothing else uses it.
  feeder.join();
  describer.join();
  Outcome outcome;
  outcome.interrupted = Interrupted();
  outcome.not_sent = Settle(outcome.interrupted);
  outcome.hint = hint_;
  return outcome;
}

void IngestPipeline::StopFeeding() {
  absl::MutexLock l(&mu_);
  stop_feeding_ = true;
}

// The feeder thread.
void IngestPipeline::Feed() {
  for (size_t n = 0; n < todo_.size(); ++n) {
    const size_t i = todo_[n];
    {
      absl::MutexLock l(&mu_);
      // Polls the interruption, which no one signals.
      const auto room = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
        return in_flight_ < options_.window || stop_feeding_;
      };
      while (!room() && !Interrupted()) {
        mu_.AwaitWithTimeout(absl::Condition(&room), absl::Milliseconds(100));
      }
      if (Interrupted() || stop_feeding_) {
        unsent_.insert(unsent_.end(), todo_.begin() + n, todo_.end());
        break;
      }
    }
    absl::StatusOr<std::string> bytes = extractor_->ReadMesh(items_[i].path);
    if (!bytes.ok()) {
      report_->FailedAt(i, std::string(bytes.status().message()));
      continue;
    }
    v1::DescribeStreamRequest request;
    request.set_tag(std::to_string(i));
    request.mutable_mesh()->set_data(*std::move(bytes));
    request.mutable_mesh()->set_filename(
        std::filesystem::path(items_[i].path).filename().string());
    *request.mutable_params() = options_.params;
    request.set_descriptor_kind(extractor_->descriptor_kind());
    report_->SetStage(i, IngestStage::kDescribing);
    {
      absl::MutexLock l(&mu_);
      ++in_flight_;
    }
    if (!describe_->Write(request)) break;  // the stream failed; see Finish
  }
  describe_->WritesDone();
}

// The describer thread.
void IngestPipeline::Describe() {
  bool insert_ok = true;
  v1::DescribeStreamResponse response;
  while (describe_->Read(&response)) {
    {
      absl::MutexLock l(&mu_);
      --in_flight_;
    }
    size_t i = 0;
    if (!absl::SimpleAtoi(response.tag(), &i) || i >= items_.size()) continue;
    if (response.has_error()) {
      report_->FailedAt(i, response.error().message());
      continue;
    }
    v1::InsertRequest request;
    request.set_id(items_[i].id);
    *request.mutable_record() = std::move(*response.mutable_record());
    for (const auto& [key, value] : items_[i].metadata) {
      (*request.mutable_metadata())[key] = value;
    }
    (*request.mutable_metadata())["path"] = items_[i].path;
    request.set_upsert(options_.upsert);
    report_->SetStage(i, IngestStage::kInserting);
    if (insert_ok && !insert_->Write(request)) {
      insert_ok = false;  // the index stream failed: stop feeding
      StopFeeding();
    }
  }
  describe_status_ = describe_->Finish();
  StopFeeding();
  insert_->WritesDone();
}

// The caller's thread.
void IngestPipeline::Acknowledge() {
  v1::InsertResponse ack;
  while (insert_->Read(&ack)) {
    auto it = index_of_id_.find(ack.id());
    if (it == index_of_id_.end()) continue;
    if (!ack.has_error()) {
      report_->Ingested(it->second);
    } else if (ack.error().code() ==
               static_cast<int>(absl::StatusCode::kAlreadyExists)) {
      report_->SkippedLate(it->second, "already stored");
    } else {
      report_->FailedAt(it->second, ack.error().message());
      // Printed once, however many items it explains.
      if (hint_.empty()) {
        hint_ = IdentityMismatchHint(ErrorReasonOf(ack.error()));
      }
    }
  }
}

// Whatever has no outcome yet failed with its stream; returns the number not
// sent because of an interruption.
int IngestPipeline::Settle(bool interrupted) {
  const absl::Status insert_status = insert_->Finish();
  std::vector<size_t> unsent;
  {
    absl::MutexLock l(&mu_);
    unsent = unsent_;
  }
  std::sort(unsent.begin(), unsent.end());
  int not_sent = 0;
  for (size_t i : todo_) {
    const bool was_unsent = std::binary_search(unsent.begin(), unsent.end(), i);
    const IngestStage stage = report_->GetStage(i);
    if (stage == IngestStage::kDone) continue;
    if (was_unsent && interrupted) {
      ++not_sent;
    } else if (was_unsent) {
      const absl::Status& why =
          !describe_status_.ok() ? describe_status_ : insert_status;
      report_->FailedAt(i, why.ok()
                               ? "not sent: a stream ended early"
                               : absl::StrCat("not sent: ", why.message()));
    } else if (stage == IngestStage::kInserting) {
      report_->FailedAt(i, insert_status.ok()
                               ? "radish-index sent no acknowledgement"
                               : std::string(insert_status.message()));
    } else {
      report_->FailedAt(i, describe_status_.ok()
                               ? "radish-extractor sent no descriptor"
                               : std::string(describe_status_.message()));
    }
  }
  return not_sent;
}

}  // namespace radish::cli
