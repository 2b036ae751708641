// What `radish ingest` says: one line per outcome (a JSON event with --json,
// a line of text, or on a terminal only failures above a progress bar) and
// the summary at the end. It also keeps each item's stage, so the pipeline
// (ingest_pipeline.h) knows at the end which items still have no outcome.
// Every method may be called from any thread.
#ifndef RADISH_CLIENTS_RADISH_INGEST_REPORT_H_
#define RADISH_CLIENTS_RADISH_INGEST_REPORT_H_

#include <chrono>
#include <cstddef>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"

namespace radish::cli {

// A mesh file to ingest and the model id it is stored under.
struct IngestItem {
  std::string path;
  std::string id;
  // Stored with the item besides its path (docs/operations.md "Payloads"):
  // format, bytes and the user's tags.
  std::map<std::string, std::string> metadata;
};

enum class IngestStage { kQueued, kDescribing, kInserting, kDone };

class IngestReport {
 public:
  // `json`: JSON lines; `terminal` (without `json`): a progress bar.
  IngestReport(std::ostream& out, bool json, bool terminal);

  // Before Start(), about items that never reach the pipeline.
  void Skipped(const IngestItem& item, const std::string& why);
  void Failed(const IngestItem& item, const std::string& reason);
  // Files a folder walk passed over, by lower-case extension ("" for none).
  void NotMeshes(std::map<std::string, int> by_extension);

  // The items the pipeline refers to by index, `to_process` of them to be
  // sent; starts the clock and the progress bar. `items` must outlive this.
  void Start(const std::vector<IngestItem>* items, int to_process);
  void SetStage(size_t i, IngestStage stage);
  IngestStage GetStage(size_t i);
  // Outcomes of item i; each sets its stage to kDone.
  void Ingested(size_t i);
  void SkippedLate(size_t i, const std::string& why);
  void FailedAt(size_t i, const std::string& reason);

  int failed();
  // The last line: counts, seconds, what was left alone, every failure.
  void Summary(int unsent, bool interrupted);

 private:
  using Clock = std::chrono::steady_clock;
  struct Failure {
    IngestItem item;
    std::string reason;
  };

  void Line(const char* what, const IngestItem& item, const std::string& detail)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void Draw() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  std::ostream& out_;
  const bool json_;
  const bool terminal_;
  absl::Mutex mu_;
  const std::vector<IngestItem>* items_ ABSL_GUARDED_BY(mu_) = nullptr;
  std::vector<IngestStage> stage_ ABSL_GUARDED_BY(mu_);
  int to_process_ ABSL_GUARDED_BY(mu_) = 0;
  int ingested_ ABSL_GUARDED_BY(mu_) = 0;
  int skipped_ ABSL_GUARDED_BY(mu_) = 0;
  std::map<std::string, int> not_meshes_ ABSL_GUARDED_BY(mu_);
  std::vector<Failure> failures_ ABSL_GUARDED_BY(mu_);
  Clock::time_point start_ ABSL_GUARDED_BY(mu_) = Clock::now();
};

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_INGEST_REPORT_H_
