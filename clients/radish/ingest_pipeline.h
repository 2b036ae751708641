// The streaming part of `radish ingest`: the items still to store go through
// one DescribeStream of radish-extractor and one Insert stream of
// radish-index, so both services (and both cores) stay busy. The folder walk
// and the check against what the index already holds come before
// (ingest_command.cc); outcomes go to an IngestReport.
//
// Threads, while Run() runs:
//   feeder     (Feed)         reads each file and writes it on the
//                             DescribeStream, keeping at most `window` meshes
//                             in flight (written, not yet answered)
//   describer  (Describe)     reads the DescribeStream's answers and writes
//                             each descriptor on the Insert stream
//   caller     (Acknowledge)  reads the Insert acknowledgements and reports
//                             each item's outcome
// Once both threads are joined, Settle() gives every item without an outcome
// the error of the stream that lost it. An interruption (the flag set, e.g.
// by SIGINT) stops the feeder only: what was sent is still described,
// inserted and acknowledged, the rest counts as not sent.
#ifndef RADISH_CLIENTS_RADISH_INGEST_PIPELINE_H_
#define RADISH_CLIENTS_RADISH_INGEST_PIPELINE_H_

#include <atomic>
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "clients/radish/extractor_client.h"
#include "clients/radish/index_client.h"
#include "clients/radish/ingest_report.h"
#include "radish/v1/descriptor.pb.h"

namespace radish::cli {

struct IngestPipelineOptions {
  v1::DescriptorParams params;  // sent with every mesh
  bool upsert = false;          // --force: replace stored ids
  // Each stream's deadline (a long ingest needs more than one call's).
  std::chrono::milliseconds stream_deadline = std::chrono::seconds(60);
  int window = 8;  // meshes in flight on the DescribeStream
  // Set by another thread (a signal handler) to stop sending; may be null.
  const std::atomic<bool>* interrupted = nullptr;
};

class IngestPipeline {
 public:
  // Sends items[i] for every i of `todo`; the report must have been
  // Start()ed with `items`. Every pointer must outlive the pipeline.
  IngestPipeline(ExtractorClient* extractor, IndexClient* index,
                 const std::vector<IngestItem>* items, std::vector<size_t> todo,
                 IngestReport* report, IngestPipelineOptions options);

  struct Outcome {
    int not_sent = 0;  // interrupted before they were sent
    bool interrupted = false;
    // What to do about the first refusal an identity mismatch explains
    // (IdentityMismatchHint); empty for none.
    std::string hint;
  };
  // Streams every item and reports each outcome; call once.
  Outcome Run();

 private:
  bool Interrupted() const;
  void Feed();
  void Describe();
  void Acknowledge();
  int Settle(bool interrupted);
  void StopFeeding();

  ExtractorClient* const extractor_;
  const std::vector<IngestItem>& items_;
  const std::vector<size_t> todo_;
  IngestReport* const report_;
  const IngestPipelineOptions options_;
  absl::flat_hash_map<std::string, size_t> index_of_id_;  // of the todo items
  const std::unique_ptr<ExtractorClient::DescribeStream> describe_;
  const std::unique_ptr<IndexClient::InsertStream> insert_;

  absl::Mutex mu_;
  int in_flight_ ABSL_GUARDED_BY(mu_) = 0;
  bool stop_feeding_ ABSL_GUARDED_BY(mu_) = false;   // a stream ended early
  std::vector<size_t> unsent_ ABSL_GUARDED_BY(mu_);  // never sent
  // The describer's; read by Settle() after it is joined.
  absl::Status describe_status_;
  // The caller's.
  std::string hint_;
};

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_INGEST_PIPELINE_H_
