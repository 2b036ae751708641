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
    std::vector<uint64_t> snaps, logs;
    for (const std::string& name : *names) {
      if (absl::EndsWith(name, ".tmp")) {
        report_->leftovers.push_back(name);
      } else if (auto g = lf::ParseFileName(lf::FileKind::kSnapshot, name)) {
        snaps.push_back(*g);
      } else if (auto g = lf::ParseFileName(lf::FileKind::kLog, name)) {
        logs.push_back(*g);
      }
    }
    std::sort(snaps.begin(), snaps.end());
    std::sort(logs.begin(), logs.end());
    const uint64_t snap_gen = snaps.empty() ? 0 : snaps.back();
    for (uint64_t g : snaps) {
      if (g < snap_gen)
        report_->leftovers.push_back(lf::FileName(lf::FileKind::kSnapshot, g));
    }
    std::vector<uint64_t> live;
    for (uint64_t g : logs) {
      if (g < snap_gen) {
        report_->leftovers.push_back(lf::FileName(lf::FileKind::kLog, g));
      } else {
        live.push_back(g);
      }
    }
    if (snap_gen > 0) {
      report_->snapshot_generation = snap_gen;
      absl::StatusOr<bool> good = VerifySnapshot(snap_gen);
      if (!good.ok()) return good.status();
      // Logs replay on top of the snapshot; without it they mean nothing.
      if (!*good) return absl::OkStatus();
    }
    for (size_t i = 0; i < live.size(); ++i) {
      absl::StatusOr<bool> good = VerifyLog(live[i], i + 1 == live.size());
      if (!good.ok()) return good.status();
      if (!*good) return absl::OkStatus();
    }
    report_->items = ids_.size();
    return absl::OkStatus();
  }

 private:
  void Problem(std::string what) {
    report_->problems.push_back(std::move(what));
  }

  // Checks `puts` and `deletes` as the store checked them before writing,
  // then applies them to the id set. False (and a problem) when they fail.
  bool CheckAndApply(const std::string& where,
                     std::vector<DescriptorRecord> puts,
                     std::vector<std::string> deletes) {
    if (!puts.empty() && !identity_) {
      Problem(absl::StrCat(where, ": items before any identity"));
      return false;
    }
    WriteBatch wb;
    wb.puts = std::move(puts);
    wb.deletes = std::move(deletes);
    for (DescriptorRecord& r : wb.puts) {
      r.descriptor.version = identity_->version;
      r.descriptor.params = identity_->params;
      r.descriptor.metric = identity_->metric;
    }
    absl::Status s = ValidateWriteBatch(
        wb, identity_,
        [this](absl::string_view id) { return ids_.contains(id); });
    if (!s.ok()) {
      Problem(absl::StrCat(where, ": ", s.message()));
      return false;
    }
    for (const DescriptorRecord& r : wb.puts) ids_.insert(r.id);
    for (const std::string& id : wb.deletes) ids_.erase(id);
    return true;
  }

  bool TakeIdentity(const std::string& where,
                    const std::optional<DescriptorIdentity>& identity) {
    if (!identity) return true;
    if (identity_ && !(*identity_ == *identity)) {
      Problem(absl::StrCat(where, ": a second, different identity"));
      return false;
    }
    identity_ = identity;
    return true;
  }

  absl::StatusOr<bool> VerifySnapshot(uint64_t gen) {
    const std::string name = lf::FileName(lf::FileKind::kSnapshot, gen);
    absl::StatusOr<std::string> data = env_->ReadFile(dir_ + "/" + name);
    if (!data.ok()) return data.status();
    report_->bytes += data->size();
    auto damaged = [&](size_t at, absl::string_view why) {
      Problem(absl::StrCat(name, " is damaged at byte ", at, ": ", why));
      return false;
    };
    if (!absl::StartsWith(*data, lf::kSnapMagic))
      return damaged(0, "bad magic");
    lf::RecordReader reader(*data, lf::kSnapMagic.size());
    uint64_t expected = 0;
    bool header = false;
    for (;;) {
      const size_t at = reader.offset();
      lf::RecordType type;
      absl::string_view payload;
      std::string why;
      switch (reader.Next(&type, &payload, &why)) {
        case lf::RecordReader::Result::kEnd:
          return damaged(at, "no end record");
        case lf::RecordReader::Result::kBad:
          return damaged(at, why);
        case lf::RecordReader::Result::kRecord:
          break;
      }
      const std::string where = absl::StrCat(name, " at byte ", at);
      lf::Decoder d(payload);
      if (type == lf::RecordType::kSnapHeader && !header) {
        std::optional<DescriptorIdentity> identity;
        uint32_t n;
        if (!d.U64(&report_->last_sequence) || !d.Identity(&identity) ||
            !d.U32(&n)) {
          return damaged(at, "bad header");
        }
        for (uint32_t i = 0; i < n; ++i) {
          std::string k, v;
          if (!d.String(&k) || !d.String(&v)) return damaged(at, "bad meta");
        }
        if (!d.U64(&expected) || !d.done()) return damaged(at, "bad header");
        if (!TakeIdentity(where, identity)) return false;
        header = true;
      } else if (type == lf::RecordType::kSnapItems && header) {
        uint32_t n;
        if (!d.U32(&n) || n > payload.size()) return damaged(at, "bad count");
        std::vector<DescriptorRecord> items(n);
        for (DescriptorRecord& r : items) {
          if (!d.Item(&r)) return damaged(at, "an item does not decode");
        }
        if (!d.done()) return damaged(at, "bytes after the items");
        for (const DescriptorRecord& r : items) {
          if (ids_.contains(r.id)) {
            return damaged(at, absl::StrCat("id '", r.id, "' appears twice"));
          }
        }
        report_->snapshot_items += n;
        if (!CheckAndApply(where, std::move(items), {})) return false;
      } else if (type == lf::RecordType::kSnapEnd && header) {
        uint64_t count;
        if (!d.U64(&count) || !d.done() || count != expected ||
            report_->snapshot_items != expected) {
          return damaged(at, "item count mismatch");
        }
        if (reader.offset() != data->size()) {
          return damaged(reader.offset(), "bytes after the end record");
        }
        return true;
      } else {
        return damaged(at, "unexpected record");
      }
    }
  }

  absl::StatusOr<bool> VerifyLog(uint64_t gen, bool is_last) {
    const std::string name = lf::FileName(lf::FileKind::kLog, gen);
    absl::StatusOr<std::string> data = env_->ReadFile(dir_ + "/" + name);
    if (!data.ok()) return data.status();
    report_->bytes += data->size();
    ++report_->logs;
    size_t valid = 0;
    std::string why;
    if (absl::StartsWith(*data, lf::kLogMagic)) {
      lf::RecordReader reader(*data, lf::kLogMagic.size());
      for (;;) {
        const size_t at = reader.offset();
        lf::RecordType type;
        absl::string_view payload;
        lf::RecordReader::Result r = reader.Next(&type, &payload, &why);
        if (r == lf::RecordReader::Result::kEnd) return true;
        if (r == lf::RecordReader::Result::kRecord &&
            type != lf::RecordType::kBatch) {
          r = lf::RecordReader::Result::kBad;
          why = "a non-batch record in a log";
        }
        if (r == lf::RecordReader::Result::kBad) {
          valid = at;
          break;
        }
        const std::string where = absl::StrCat(name, " at byte ", at);
        // No spans: every item is decoded in full.
        absl::StatusOr<lf::Batch> b = lf::DecodeBatch(payload);
        if (!b.ok()) {
          Problem(absl::StrCat(where, ": ", b.status().message()));
          return false;
        }
        // Write numbers batches consecutively across logs and snapshots.
        if (b->seq != report_->last_sequence + 1) {
          Problem(absl::StrCat(where, ": batch sequence ", b->seq,
                               " does not follow ", report_->last_sequence));
          return false;
        }
        if (!TakeIdentity(where, b->identity)) return false;
        report_->puts += b->puts.size();
        report_->deletes += b->deletes.size();
        if (!CheckAndApply(where, std::move(b->puts), std::move(b->deletes))) {
          return false;
        }
        report_->last_sequence = b->seq;
        ++report_->batches;
      }
    } else if (lf::kLogMagic.substr(0, data->size()) == *data) {
      why = "the file header is incomplete";
    } else {
      why = "bad magic";
    }
    if (!is_last) {
      Problem(absl::StrCat(name, " is damaged at byte ", valid, " (", why,
                           ") but newer logs follow it"));
      return false;
    }
    report_->torn_tail = true;
    report_->tail_file = name;
    report_->tail_offset = valid;
    report_->tail_bytes = data->size() - valid;
    report_->tail_reason = why;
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
