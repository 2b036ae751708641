#include "index/storage/log_salvage.h"

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "absl/container/btree_map.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "index/storage/crc32c.h"
#include "index/storage/log_format.h"
#include "index/storage/log_store.h"
#include "index/storage/log_verify.h"
#include "index/storage/store_content.h"

namespace radish::index {
namespace lf = log_format;
namespace {

// Items are written to the new store in batches of about this size.
constexpr size_t kWriteBatchBytes = 4 << 20;
// Items that cannot be written are named up to this many times.
constexpr int kNamedLosses = 20;

std::string Normal(const std::string& path) {
  std::string p = std::filesystem::path(path).lexically_normal().string();
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  return p;
}

// Where an item's bytes lie: a file of `files_` and a span in it.
struct Source {
  size_t file = 0;
  uint64_t offset = 0;
  uint32_t length = 0;
  uint32_t crc = 0;
};

class Salvager {
 public:
  Salvager(FileEnv* env, SalvageReport* report) : env_(env), r_(report) {}

  absl::Status Run() {
    absl::StatusOr<std::vector<std::string>> names = env_->ListDir(r_->from);
    if (!names.ok()) return names.status();
    const LogDirPlan plan = PlanLogDir(r_->from, *names);
    if (!plan.missing.empty()) {
      ++r_->files_lost;
      r_->notes.push_back(plan.missing);
    }
    if (!plan.superseded.empty()) {
      r_->notes.push_back(absl::StrCat(plan.superseded.size(),
                                       " files of superseded generations were "
                                       "not read (a finished compaction's)"));
    }
    uint64_t last_seq = 0;
    bool header_lost = false;
    if (plan.snapshot > 0) {
      if (absl::Status s = ReadSnap(plan.snapshot, &last_seq, &header_lost);
          !s.ok()) {
        return s;
      }
    }
    for (size_t i = 0; i < plan.logs.size(); ++i) {
      const bool newest = i + 1 == plan.logs.size();
      if (absl::Status s =
              ReadOneLog(plan.logs[i], newest, &last_seq, &header_lost);
          !s.ok()) {
        return s;
      }
    }
    return Write();
  }

 private:
  void Lost(const LogDamage& d) {
    r_->bytes_lost += d.bytes;
    r_->batches_lost += d.batches;
    // The batches a damaged stretch held: one loss, not two.
    if (d.batches > 0 && !r_->damage.empty()) {
      LogDamage& last = r_->damage.back();
      if (last.path == d.path && last.offset + last.bytes == d.offset) {
        last.batches += d.batches;
        return;
      }
    }
    r_->damage.push_back(d);
  }

  // The bytes of `path`, or nullopt (noted as lost) when they cannot be read.
  std::optional<std::string> Read(const std::string& path) {
    absl::StatusOr<std::string> data = env_->ReadFile(path);
    if (!data.ok()) {
      ++r_->files_lost;
      r_->notes.push_back(absl::StrCat("cannot read ", path, ": ",
                                       data.status().message(), "; all lost"));
      return std::nullopt;
    }
    r_->bytes_read += data->size();
    files_.push_back(path);
    return *std::move(data);
  }

  absl::Status ReadSnap(uint64_t gen, uint64_t* last_seq, bool* header_lost) {
    const std::string path =
        absl::StrCat(r_->from, "/", lf::FileName(lf::FileKind::kSnapshot, gen));
    std::optional<std::string> data = Read(path);
    if (!data) return absl::OkStatus();
    r_->snapshot_generation = gen;
    bool header = false;
    const size_t file = files_.size() - 1;
    absl::Status s = ReadSnapshot(
        path, *data,
        [&](SnapshotHeader& h) {
          header = true;
          *last_seq = h.last_seq;
          r_->snapshot_items_expected = h.count;
          if (h.identity) identity_ = *h.identity;
          for (auto& [k, v] : h.meta) meta_[k] = std::move(v);
          return absl::OkStatus();
        },
        [&](const SnapshotItems& items) {
          for (const lf::ItemSpan& span : items.spans) {
            Put(file, items.payload_offset, items.payload, span);
          }
          r_->snapshot_items += items.spans.size();
          return absl::OkStatus();
        },
        [&](const LogDamage& d) { Lost(d); });
    if (!s.ok()) return s;
    if (!header) {
      *header_lost = true;
      r_->notes.push_back(absl::StrCat(
          path,
          ": its header is lost (the meta entries and sequence number it "
          "held); the logs' first batch is taken to follow it"));
    } else if (r_->snapshot_items < r_->snapshot_items_expected) {
      r_->items_lost += r_->snapshot_items_expected - r_->snapshot_items;
    }
    return absl::OkStatus();
  }

  absl::Status ReadOneLog(uint64_t gen, bool newest, uint64_t* last_seq,
                          bool* header_lost) {
    const std::string name = lf::FileName(lf::FileKind::kLog, gen);
    const std::string path = absl::StrCat(r_->from, "/", name);
    std::optional<std::string> data = Read(path);
    if (!data) return absl::OkStatus();
    ++r_->logs;
    const size_t file = files_.size() - 1;
    absl::StatusOr<std::optional<TornTail>> tail = ReadLog(
        path, *data, newest, last_seq,
        [&](LogBatch& b) {
          if (b.batch.identity && !identity_) identity_ = *b.batch.identity;
          for (const lf::ItemSpan& span : b.spans) {
            Put(file, b.payload_offset, b.payload, span);
          }
          for (const std::string& id : b.batch.deletes) {
            r_->deletes += items_.erase(id);
          }
          for (auto& [k, v] : b.batch.meta) meta_[k] = std::move(v);
          r_->puts += b.spans.size();
          ++r_->batches;
          *header_lost = false;
          return absl::OkStatus();
        },
        [&](const LogDamage& d) {
          if (d.batches > 0 && *header_lost) {
            // The first batch after a snapshot whose header (and so its
            // sequence number) is lost: no gap can be told.
            *header_lost = false;
            return;
          }
          Lost(d);
        });
    if (!tail.ok()) return tail.status();
    if (*tail) {
      r_->torn_tail = true;
      r_->tail_file = path;
      r_->tail = **tail;
    }
    return absl::OkStatus();
  }

  void Put(size_t file, uint64_t payload_offset, absl::string_view payload,
           const lf::ItemSpan& span) {
    absl::string_view bytes = payload.substr(span.offset, span.length);
    std::string id;
    lf::Decoder(bytes).String(&id);
    items_.insert_or_assign(
        std::move(id),
        Source{file, payload_offset + span.offset,
               static_cast<uint32_t>(span.length), crc32c::Value(bytes)});
  }

  absl::Status Write() {
    absl::StatusOr<std::unique_ptr<LogStore>> store =
        LogStore::Open(r_->to, {.env = env_, .compact_log_bytes = 0});
    if (!store.ok()) return store.status();
    if (!identity_ && !items_.empty()) {
      r_->notes.push_back(
          absl::StrCat("no intact record names the descriptor identity: the ",
                       items_.size(), " items found cannot be written"));
      r_->items_lost += items_.size();
      items_.clear();
    }
    std::map<size_t, std::unique_ptr<RandomAccessFile>> open;
    WriteBatch batch;
    for (auto& [k, v] : meta_) batch.meta.emplace_back(k, v);
    r_->meta = batch.meta.size();
    size_t batch_bytes = 0;
    int named = 0;
    auto flush = [&]() -> absl::Status {
      if (batch.puts.empty() && batch.meta.empty()) return absl::OkStatus();
      r_->items += batch.puts.size();
      absl::Status s = (*store)->Write(std::move(batch));
      batch = WriteBatch();
      batch_bytes = 0;
      return s;
    };
    std::string buf;
    for (const auto& [id, src] : items_) {
      auto& f = open[src.file];
      if (f == nullptr) {
        absl::StatusOr<std::unique_ptr<RandomAccessFile>> opened =
            env_->NewRandomAccessFile(files_[src.file]);
        if (!opened.ok()) return opened.status();
        f = *std::move(opened);
      }
      if (absl::Status s = f->Read(src.offset, src.length, &buf); !s.ok()) {
        return s;
      }
      absl::StatusOr<DescriptorRecord> rec =
          crc32c::Value(buf) == src.crc
              ? lf::DecodeItem(buf)
              : absl::DataLossError("the file changed while salvaging");
      absl::Status valid = rec.status();
      if (rec.ok()) {
        rec->descriptor.version = identity_->version;
        rec->descriptor.params = identity_->params;
        rec->descriptor.metric = identity_->metric;
        WriteBatch one;
        one.puts.push_back(*rec);
        valid = ValidateWriteBatch(one, identity_,
                                   [](absl::string_view) { return false; });
      }
      if (!valid.ok()) {
        ++r_->items_lost;
        if (named++ < kNamedLosses) {
          r_->notes.push_back(absl::StrCat(
              "item '", id, "' at byte ", src.offset, " of ", files_[src.file],
              " is not written: ", valid.message()));
        }
        continue;
      }
      batch_bytes += buf.size();
      batch.puts.push_back(*std::move(rec));
      if (batch_bytes >= kWriteBatchBytes) {
        if (absl::Status s = flush(); !s.ok()) return s;
      }
    }
    if (named > kNamedLosses) {
      r_->notes.push_back(absl::StrCat("and ", named - kNamedLosses,
                                       " more items not written"));
    }
    if (absl::Status s = flush(); !s.ok()) return s;
    if (r_->items == 0 && identity_) {
      r_->notes.push_back(
          "no items: the descriptor identity lock is not carried over (the "
          "first insert into the new directory sets it)");
    }
    store->reset();
    absl::StatusOr<LogVerifyReport> check = VerifyLogStore(r_->to, env_);
    if (!check.ok()) return check.status();
    r_->verified = check->ok() && !check->torn_tail;
    if (!r_->verified) {
      r_->notes.push_back(absl::StrCat("the new directory does not verify:\n",
                                       check->Summary()));
    }
    return absl::OkStatus();
  }

  FileEnv* const env_;
  SalvageReport* const r_;
  std::vector<std::string> files_;  // paths read, by Source::file
  std::optional<DescriptorIdentity> identity_;
  absl::btree_map<std::string, Source> items_;
  absl::btree_map<std::string, std::string> meta_;
};

}  // namespace

bool SalvageReport::lossless() const {
  return damage.empty() && items_lost == 0 && batches_lost == 0 &&
         files_lost == 0;
}

std::string SalvageReport::Summary() const {
  std::string out = absl::StrCat("salvage of ", from, " into ", to, "\n");
  if (snapshot_generation > 0) {
    absl::StrAppend(&out, "snapshot generation ", snapshot_generation, ": ",
                    snapshot_items, " items read");
    if (snapshot_items_expected != snapshot_items) {
      absl::StrAppend(&out, " of ", snapshot_items_expected);
    }
    absl::StrAppend(&out, "\n");
  } else {
    absl::StrAppend(&out, "no snapshot read\n");
  }
  absl::StrAppend(&out, logs, " logs: ", batches, " intact batches (", puts,
                  " puts, ", deletes, " deletes applied), ", bytes_read,
                  " bytes read\n");
  for (const LogDamage& d : damage) {
    absl::StrAppend(&out, "LOST: ", d.path, " at byte ", d.offset);
    if (d.bytes > 0) absl::StrAppend(&out, ", ", d.bytes, " bytes");
    if (d.batches > 0) {
      absl::StrAppend(&out, ", ", d.batches,
                      d.batches == 1 ? " batch" : " batches");
    }
    absl::StrAppend(&out, ": ", d.why, "\n");
  }
  if (torn_tail) {
    absl::StrAppend(&out, "torn tail of ", tail.bytes, " bytes at byte ",
                    tail.offset, " of ", tail_file, " (", tail.reason,
                    "): an append a crash interrupted, never acknowledged\n");
  }
  for (const std::string& n : notes) absl::StrAppend(&out, "NOTE: ", n, "\n");
  absl::StrAppend(&out, "wrote ", items, " items and ", meta,
                  " meta entries to ", to,
                  verified ? " (verified OK)\n" : " (does NOT verify)\n");
  if (lossless()) {
    absl::StrAppend(&out, "nothing lost");
  } else {
    absl::StrAppend(&out, "lost: ", bytes_lost, " bytes in ", damage.size(),
                    " damaged places, ", files_lost, " files, ", batches_lost,
                    " batches, ", items_lost, " items");
  }
  return out;
}

absl::StatusOr<SalvageReport> SalvageLogStore(const std::string& from,
                                              const std::string& to,
                                              FileEnv* env) {
  if (env == nullptr) env = FileEnv::Posix();
  SalvageReport report;
  report.from = Normal(from);
  report.to = Normal(to);
  if (report.from == report.to ||
      absl::StartsWith(report.to, report.from + "/")) {
    return absl::InvalidArgumentError(
        absl::StrCat("salvage writes a new directory: ", to, " must not be ",
                     from, " or inside it"));
  }
  absl::StatusOr<std::vector<std::string>> existing = env->ListDir(report.to);
  if (existing.ok() && !existing->empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        report.to, " is not empty; salvage writes only into a new directory"));
  }
  if (!existing.ok() &&
      existing.status().code() != absl::StatusCode::kNotFound) {
    return existing.status();
  }
  // Shared: no server may write (or start on) the directory meanwhile.
  absl::StatusOr<std::unique_ptr<FileLock>> lock =
      env->LockFile(absl::StrCat(report.from, "/", lf::kLockFileName),
                    FileEnv::LockMode::kShared);
  if (!lock.ok()) {
    if (lock.status().code() != absl::StatusCode::kFailedPrecondition) {
      return lock.status();
    }
    return absl::FailedPreconditionError(absl::StrCat(
        "data directory ", report.from, " is ", lock.status().message(),
        "; stop that radish-index first (salvage reads a directory nothing "
        "writes)"));
  }
  Salvager salvager(env, &report);
  if (absl::Status s = salvager.Run(); !s.ok()) return s;
  return report;
}

}  // namespace radish::index
