#include "index/storage/log_verify.h"

#include <algorithm>
#include <optional>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "index/storage/log_format.h"
#include "index/storage/log_reader.h"
#include "index/storage/store_content.h"

namespace radish::index {
namespace lf = log_format;
namespace {

class Verifier {
 public:
  Verifier(std::string dir, FileEnv* env, LogVerifyReport* report)
      : dir_(std::move(dir)), env_(env), report_(report) {}

  absl::Status Run() {
    absl::StatusOr<std::vector<std::string>> names = env_->ListDir(dir_);
    if (!names.ok()) return names.status();
    // Shared: keeps a server from starting (and changing files) meanwhile,
    // never waits, creates nothing. A running server does not stop the check.
    absl::StatusOr<std::unique_ptr<FileLock>> lock = env_->LockFile(
        absl::StrCat(dir_, "/", lf::kLockFileName), FileEnv::LockMode::kShared);
    if (!lock.ok()) {
      if (lock.status().code() != absl::StatusCode::kFailedPrecondition) {
        return lock.status();
      }
      report_->in_use = std::string(lock.status().message());
    }
    const LogDirPlan plan = PlanLogDir(dir_, *names);
    report_->leftovers = plan.temporary;
    report_->leftovers.insert(report_->leftovers.end(), plan.superseded.begin(),
                              plan.superseded.end());
    report_->snapshot_generation = plan.snapshot;
    if (absl::Status s = CheckLogDirPlan(plan); !s.ok()) {
      return Problem(s);
    }
    if (plan.snapshot > 0) {
      absl::StatusOr<bool> good = VerifySnapshot(plan.snapshot);
      if (!good.ok() || !*good) return good.status();
    }
    for (size_t i = 0; i < plan.logs.size(); ++i) {
      absl::StatusOr<bool> good =
          VerifyLog(plan.logs[i], i + 1 == plan.logs.size());
      if (!good.ok() || !*good) return good.status();
    }
    report_->items = ids_.size();
    return absl::OkStatus();
  }

 private:
  // Records a problem; reading stops there.
  absl::Status Problem(const absl::Status& s) {
    report_->problems.push_back(std::string(s.message()));
    return absl::OkStatus();
  }

  std::string PathOf(lf::FileKind kind, uint64_t gen) const {
    return absl::StrCat(dir_, "/", lf::FileName(kind, gen));
  }

  // Checks `puts` and `deletes` as the store checked them before writing,
  // then applies them to the id set.
  absl::Status CheckAndApply(std::vector<DescriptorRecord> puts,
                             std::vector<std::string> deletes) {
    if (!puts.empty() && !identity_) {
      return absl::DataLossError("items before any identity");
    }
    WriteBatch wb;
    wb.puts = std::move(puts);
    wb.deletes = std::move(deletes);
    for (DescriptorRecord& r : wb.puts) {
      r.descriptor.version = identity_->version;
      r.descriptor.params = identity_->params;
      r.descriptor.metric = identity_->metric;
    }
    if (absl::Status s = ValidateWriteBatch(
            wb, identity_,
            [this](absl::string_view id) { return ids_.contains(id); });
        !s.ok()) {
      return s;
    }
    for (const DescriptorRecord& r : wb.puts) ids_.insert(r.id);
    for (const std::string& id : wb.deletes) ids_.erase(id);
    return absl::OkStatus();
  }

  absl::Status TakeIdentity(const std::optional<DescriptorIdentity>& identity) {
    if (!identity) return absl::OkStatus();
    if (identity_ && !(*identity_ == *identity)) {
      return absl::DataLossError("a second, different identity");
    }
    identity_ = identity;
    return absl::OkStatus();
  }

  // Every item decoded in full (the store reads only the ids on open).
  static absl::StatusOr<std::vector<DescriptorRecord>> DecodeItems(
      absl::string_view payload, const std::vector<lf::ItemSpan>& spans) {
    std::vector<DescriptorRecord> items;
    items.reserve(spans.size());
    for (const lf::ItemSpan& span : spans) {
      absl::StatusOr<DescriptorRecord> r =
          lf::DecodeItem(payload.substr(span.offset, span.length));
      if (!r.ok()) return r.status();
      items.push_back(*std::move(r));
    }
    return items;
  }

  // False when a problem was found.
  absl::StatusOr<bool> VerifySnapshot(uint64_t gen) {
    const std::string path = PathOf(lf::FileKind::kSnapshot, gen);
    absl::StatusOr<std::string> data = env_->ReadFile(path);
    if (!data.ok()) return data.status();
    report_->bytes += data->size();
    absl::Status s = ReadSnapshot(
        path, *data,
        [&](SnapshotHeader& h) {
          report_->last_sequence = h.last_seq;
          return TakeIdentity(h.identity);
        },
        [&](const SnapshotItems& chunk) -> absl::Status {
          absl::StatusOr<std::vector<DescriptorRecord>> items =
              DecodeItems(chunk.payload, chunk.spans);
          if (!items.ok()) return items.status();
          for (const DescriptorRecord& r : *items) {
            if (ids_.contains(r.id)) {
              return absl::DataLossError(
                  absl::StrCat("id '", r.id, "' appears twice"));
            }
          }
          report_->snapshot_items += items->size();
          return CheckAndApply(*std::move(items), {});
        });
    if (!s.ok()) {
      Problem(s).IgnoreError();
      return false;
    }
    return true;
  }

  absl::StatusOr<bool> VerifyLog(uint64_t gen, bool newest) {
    const std::string path = PathOf(lf::FileKind::kLog, gen);
    absl::StatusOr<std::string> data = env_->ReadFile(path);
    if (!data.ok()) return data.status();
    report_->bytes += data->size();
    ++report_->logs;
    absl::StatusOr<std::optional<TornTail>> tail = ReadLog(
        path, *data, newest, &report_->last_sequence,
        [&](LogBatch& b) -> absl::Status {
          absl::StatusOr<std::vector<DescriptorRecord>> puts =
              DecodeItems(b.payload, b.spans);
          if (!puts.ok()) return puts.status();
          if (absl::Status s = TakeIdentity(b.batch.identity); !s.ok()) {
            return s;
          }
          report_->puts += puts->size();
          report_->deletes += b.batch.deletes.size();
          if (absl::Status s =
                  CheckAndApply(*std::move(puts), std::move(b.batch.deletes));
              !s.ok()) {
            return s;
          }
          ++report_->batches;
          return absl::OkStatus();
        });
    if (!tail.ok()) {
      Problem(tail.status()).IgnoreError();
      return false;
    }
    if (*tail) {
      report_->torn_tail = true;
      report_->tail_file = lf::FileName(lf::FileKind::kLog, gen);
      report_->tail_offset = (*tail)->offset;
      report_->tail_bytes = (*tail)->bytes;
      report_->tail_reason = (*tail)->reason;
    }
    return true;
  }

  const std::string dir_;
  FileEnv* const env_;
  LogVerifyReport* const report_;
  std::optional<DescriptorIdentity> identity_;
  absl::flat_hash_set<std::string> ids_;
};

}  // namespace

std::string LogVerifyReport::Summary() const {
  std::string out;
  if (!in_use.empty()) {
    absl::StrAppend(&out, "the directory is in use (", in_use,
                    "): the files are checked as they are now; a batch "
                    "being appended may show as a torn tail\n");
  }
  if (snapshot_generation > 0) {
    absl::StrAppend(&out, "snapshot generation ", snapshot_generation, ": ",
                    snapshot_items, " items\n");
  } else {
    absl::StrAppend(&out, "no snapshot\n");
  }
  absl::StrAppend(&out, logs, " logs: ", batches, " batches, ", puts, " puts, ",
                  deletes, " deletes, last sequence ", last_sequence, "\n",
                  items, " items stored, ", bytes, " bytes read\n");
  if (torn_tail) {
    absl::StrAppend(&out, "torn tail of ", tail_bytes, " bytes at byte ",
                    tail_offset, " of ", tail_file, " (", tail_reason,
                    "): the next open drops it\n");
  }
  for (const std::string& f : leftovers) {
    absl::StrAppend(&out, "leftover ", f, ": the next open deletes it\n");
  }
  for (const std::string& p : problems)
    absl::StrAppend(&out, "PROBLEM: ", p, "\n");
  absl::StrAppend(&out, ok() ? "OK" : "FAILED");
  return out;
}

absl::StatusOr<LogVerifyReport> VerifyLogStore(const std::string& dir,
                                               FileEnv* env) {
  LogVerifyReport report;
  Verifier v(dir, env != nullptr ? env : FileEnv::Posix(), &report);
  if (absl::Status s = v.Run(); !s.ok()) return s;
  return report;
}

}  // namespace radish::index
