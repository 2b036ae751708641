#include "index/storage/log_reader.h"

#include <algorithm>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace radish::index {
namespace lf = log_format;
namespace {

std::string Name(lf::FileKind kind, uint64_t gen) {
  return lf::FileName(kind, gen);
}

uint64_t SeqOf(absl::string_view payload) {
  uint64_t seq = 0;
  lf::Decoder(payload).U64(&seq);
  return seq;
}

// The next intact batch at or after `from` that can follow batch `last`.
// Every batch record is longer than a byte, so at most `data.size()` more.
std::optional<size_t> FindIntactBatch(absl::string_view data, size_t from,
                                      uint64_t last) {
  const uint64_t most = last + data.size();
  return lf::FindIntactRecord(
      data, from, [&](lf::RecordType type, absl::string_view payload) {
        if (type != lf::RecordType::kBatch || payload.size() < 8) return false;
        const uint64_t seq = SeqOf(payload);
        return seq > last && seq <= most;
      });
}

std::optional<size_t> FindIntactSnapshotRecord(absl::string_view data,
                                               size_t from) {
  return lf::FindIntactRecord(data, from,
                              [](lf::RecordType type, absl::string_view) {
                                return type != lf::RecordType::kBatch;
                              });
}

absl::Status Prefixed(const absl::Status& s, const std::string& path,
                      uint64_t offset) {
  return absl::Status(
      s.code(), absl::StrCat(path, " at byte ", offset, ": ", s.message()));
}

// Reports damage: DATA_LOSS without a sink, else to the sink (and OK, so
// that the reader resumes).
absl::Status Damage(const LogDamageSink& sink, LogDamage d) {
  if (!sink) return absl::DataLossError(d.Message());
  sink(d);
  return absl::OkStatus();
}

}  // namespace

std::string LogDamage::Message() const {
  return absl::StrCat(path, " is damaged at byte ", offset, ": ", why);
}

LogDirPlan PlanLogDir(const std::string& dir,
                      const std::vector<std::string>& names) {
  LogDirPlan plan;
  std::vector<uint64_t> snaps, logs;
  for (const std::string& name : names) {
    if (absl::EndsWith(name, ".tmp")) {
      plan.temporary.push_back(name);
    } else if (auto g = lf::ParseFileName(lf::FileKind::kSnapshot, name)) {
      snaps.push_back(*g);
    } else if (auto g = lf::ParseFileName(lf::FileKind::kLog, name)) {
      logs.push_back(*g);
    }
  }
  std::sort(snaps.begin(), snaps.end());
  std::sort(logs.begin(), logs.end());
  plan.snapshot = snaps.empty() ? 0 : snaps.back();
  for (uint64_t g : snaps) {
    if (g < plan.snapshot) {
      plan.superseded.push_back(Name(lf::FileKind::kSnapshot, g));
    }
  }
  for (uint64_t g : logs) {
    if (g < plan.snapshot) {
      plan.superseded.push_back(Name(lf::FileKind::kLog, g));
    } else {
      plan.logs.push_back(g);
    }
  }
  auto path = [&](lf::FileKind kind, uint64_t gen) {
    return absl::StrCat(dir, "/", Name(kind, gen));
  };
  const uint64_t first = std::max<uint64_t>(plan.snapshot, 1);
  if (plan.logs.empty()) {
    if (plan.snapshot > 0) {
      plan.missing = absl::StrCat(path(lf::FileKind::kLog, plan.snapshot),
                                  " is missing: it is created before ",
                                  Name(lf::FileKind::kSnapshot, plan.snapshot),
                                  " and holds every batch written after it");
    }
  } else if (plan.logs.front() != first) {
    const uint64_t oldest = plan.logs.front();
    plan.missing = absl::StrCat(
        path(lf::FileKind::kSnapshot, oldest), " is missing: the oldest log, ",
        Name(lf::FileKind::kLog, oldest),
        ", continues from it (a compaction writes the snapshot before it "
        "deletes older files)");
    if (plan.snapshot > 0) {
      absl::StrAppend(
          &plan.missing, ", and ", Name(lf::FileKind::kLog, plan.snapshot),
          ", which would continue from ",
          Name(lf::FileKind::kSnapshot, plan.snapshot), ", is missing too");
    }
  } else {
    for (size_t i = 0; i + 1 < plan.logs.size(); ++i) {
      if (plan.logs[i + 1] != plan.logs[i] + 1) {
        plan.missing = absl::StrCat(
            path(lf::FileKind::kLog, plan.logs[i] + 1), " is missing between ",
            Name(lf::FileKind::kLog, plan.logs[i]), " and ",
            Name(lf::FileKind::kLog, plan.logs[i + 1]));
        break;
      }
    }
  }
  return plan;
}

absl::Status CheckLogDirPlan(const LogDirPlan& plan) {
  if (plan.missing.empty()) return absl::OkStatus();
  return absl::DataLossError(
      absl::StrCat(plan.missing, "; refusing to open without it"));
}

absl::StatusOr<std::optional<TornTail>> ReadLog(
    const std::string& path, absl::string_view data, bool newest,
    uint64_t* last_seq, absl::FunctionRef<absl::Status(LogBatch&)> on_batch,
    const LogDamageSink& on_damage) {
  size_t start = lf::kLogMagic.size();
  if (!absl::StartsWith(data, lf::kLogMagic)) {
    // A log being created: its magic written in part, or not yet at all.
    const bool creating =
        data.size() <= lf::kLogMagic.size() &&
        (lf::kLogMagic.substr(0, data.size()) == data ||
         std::all_of(data.begin(), data.end(), [](char c) { return c == 0; }));
    if (newest && creating) {
      return TornTail{0, data.size(), "the file header is incomplete"};
    }
    std::optional<size_t> next;
    if (on_damage) next = FindIntactBatch(data, 0, *last_seq);
    const size_t end = next ? *next : data.size();
    if (absl::Status s = Damage(
            on_damage,
            {.path = path, .offset = 0, .bytes = end, .why = "bad magic"});
        !s.ok()) {
      return s;
    }
    if (!next) return std::nullopt;
    start = *next;
  }
  lf::RecordReader reader(data, start);
  LogBatch b;
  for (;;) {
    const size_t at = reader.offset();
    lf::RecordType type;
    std::string why;
    const lf::RecordReader::Result r = reader.Next(&type, &b.payload, &why);
    if (r == lf::RecordReader::Result::kEnd) return std::nullopt;
    if (r == lf::RecordReader::Result::kRecord) {
      if (type != lf::RecordType::kBatch) {
        why = absl::StrCat("a record of type ", static_cast<int>(type),
                           " (not a batch) in a log");
      } else if (absl::StatusOr<lf::Batch> d =
                     lf::DecodeBatch(b.payload, &b.spans);
                 d.ok()) {
        b.batch = *std::move(d);
      } else {
        why = std::string(d.status().message());
      }
    }
    if (!why.empty()) {
      // Only a record the reader could not check may be an interrupted
      // append: a checksum that holds means the bytes were written so.
      const bool unchecked = r == lf::RecordReader::Result::kBad;
      std::optional<size_t> next = FindIntactBatch(data, at + 1, *last_seq);
      if (newest && unchecked && !next) {
        return TornTail{at, data.size() - at, why};
      }
      if (next) {
        absl::StrAppend(&why, "; an intact batch (sequence ",
                        SeqOf(data.substr(*next + lf::kHeaderSize)),
                        ") follows at byte ", *next);
      }
      if (!newest) absl::StrAppend(&why, "; newer logs follow this one");
      if (unchecked) {
        absl::StrAppend(&why, ", so this is not the torn tail a crash leaves");
      }
      const size_t end = next ? *next : data.size();
      if (absl::Status s = Damage(
              on_damage,
              {.path = path, .offset = at, .bytes = end - at, .why = why});
          !s.ok()) {
        return s;
      }
      if (!next) return std::nullopt;
      reader = lf::RecordReader(data, *next);
      continue;
    }
    const uint64_t seq = b.batch.seq;
    if (seq != *last_seq + 1) {
      const bool repeats = seq <= *last_seq;
      std::string what =
          absl::StrCat("batch sequence ", seq, " does not follow ", *last_seq);
      if (repeats) {
        absl::StrAppend(&what, " (a batch repeated or out of order)");
      } else {
        absl::StrAppend(&what, ": ",
                        seq - *last_seq == 2
                            ? absl::StrCat("batch ", seq - 1, " is")
                            : absl::StrCat("batches ", *last_seq + 1, "..",
                                           seq - 1, " are"),
                        " missing");
      }
      LogDamage gap{.path = path, .offset = at, .why = what};
      if (repeats) {
        gap.bytes = reader.offset() - at;
      } else {
        gap.batches = seq - *last_seq - 1;
      }
      if (absl::Status s = Damage(on_damage, std::move(gap)); !s.ok()) {
        return s;
      }
      // Salvage skips a batch that repeats and keeps one after a gap.
      if (repeats) continue;
    }
    b.offset = at;
    b.payload_offset = at + lf::kHeaderSize;
    if (absl::Status s = on_batch(b); !s.ok()) return Prefixed(s, path, at);
    *last_seq = seq;
  }
}

absl::Status ReadSnapshot(
    const std::string& path, absl::string_view data,
    absl::FunctionRef<absl::Status(SnapshotHeader&)> on_header,
    absl::FunctionRef<absl::Status(const SnapshotItems&)> on_items,
    const LogDamageSink& on_damage) {
  // Reports damage at `at` reaching to the next intact record at or after
  // `from`, which it returns (nullopt: none; reading ends).
  auto damaged = [&](size_t at, std::string why,
                     size_t from) -> absl::StatusOr<std::optional<size_t>> {
    absl::StrAppend(&why,
                    "; snapshots are renamed into place only when complete, "
                    "so the medium or another writer corrupted it");
    // Open and --verify stop here; only salvage needs to know what follows.
    std::optional<size_t> next;
    if (on_damage) next = FindIntactSnapshotRecord(data, from);
    const size_t end = next ? *next : data.size();
    if (absl::Status s = Damage(on_damage, {.path = path,
                                            .offset = at,
                                            .bytes = end - at,
                                            .why = std::move(why)});
        !s.ok()) {
      return s;
    }
    return next;
  };
  size_t start = lf::kSnapMagic.size();
  if (!absl::StartsWith(data, lf::kSnapMagic)) {
    absl::StatusOr<std::optional<size_t>> next = damaged(0, "bad magic", 0);
    if (!next.ok()) return next.status();
    if (!*next) return absl::OkStatus();
    start = **next;
  }
  lf::RecordReader reader(data, start);
  uint64_t expected = 0, seen = 0;
  bool header = false;
  for (;;) {
    const size_t at = reader.offset();
    lf::RecordType type;
    absl::string_view payload;
    std::string why;
    const lf::RecordReader::Result r = reader.Next(&type, &payload, &why);
    if (r == lf::RecordReader::Result::kEnd) {
      return Damage(on_damage,
                    {.path = path, .offset = at, .why = "no end record"});
    }
    lf::Decoder d(payload);
    if (r != lf::RecordReader::Result::kRecord) {
      // why is set: resume at the next intact record.
    } else if (type == lf::RecordType::kSnapHeader) {
      SnapshotHeader h;
      uint32_t n = 0;
      if (header) {
        why = "a second header";
      } else if (!d.U64(&h.last_seq) || !d.Identity(&h.identity) ||
                 !d.U32(&n) || n > payload.size()) {
        why = "bad header";
      } else {
        h.meta.resize(n);
        for (auto& [k, v] : h.meta) {
          if (why.empty() && (!d.String(&k) || !d.String(&v))) why = "bad meta";
        }
        if (why.empty() && (!d.U64(&h.count) || !d.done())) why = "bad header";
      }
      if (why.empty()) {
        if (absl::Status s = on_header(h); !s.ok())
          return Prefixed(s, path, at);
        expected = h.count;
        header = true;
        continue;
      }
    } else if (type == lf::RecordType::kSnapItems) {
      SnapshotItems items;
      uint32_t n = 0;
      // Salvage keeps items whose header was lost to damage.
      if (!header && !on_damage) {
        why = "items before the header";
      } else if (!d.U32(&n) || n > payload.size()) {
        why = "bad item count";
      } else {
        items.spans.resize(n);
        std::string id;
        for (lf::ItemSpan& span : items.spans) {
          span.offset = payload.size() - d.remaining();
          if (!d.ItemId(&id)) {
            why = "an item does not decode";
            break;
          }
          span.length = payload.size() - d.remaining() - span.offset;
        }
        if (why.empty() && !d.done()) why = "bytes after the items";
      }
      if (why.empty()) {
        items.offset = at;
        items.payload_offset = at + lf::kHeaderSize;
        items.payload = payload;
        if (absl::Status s = on_items(items); !s.ok()) {
          return Prefixed(s, path, at);
        }
        seen += n;
        continue;
      }
    } else if (type == lf::RecordType::kSnapEnd) {
      uint64_t count = 0;
      if (!d.U64(&count) || !d.done()) {
        why = "bad end record";
      } else if (!header || count != expected || seen != expected) {
        why = absl::StrCat("item count mismatch: the header says ", expected,
                           ", the end record ", count, ", ", seen, " read");
      }
      if (why.empty() || on_damage) {
        // The end: salvage reports a mismatch and stops here too.
        if (!why.empty()) {
          if (absl::Status s =
                  Damage(on_damage, {.path = path, .offset = at, .why = why});
              !s.ok()) {
            return s;
          }
        }
        if (reader.offset() == data.size()) return absl::OkStatus();
        return Damage(on_damage, {.path = path,
                                  .offset = reader.offset(),
                                  .bytes = data.size() - reader.offset(),
                                  .why = "bytes after the end record"});
      }
    } else {
      why = "a batch record in a snapshot";
    }
    absl::StatusOr<std::optional<size_t>> next = damaged(at, why, at + 1);
    if (!next.ok()) return next.status();
    if (!*next) return absl::OkStatus();
    reader = lf::RecordReader(data, **next);
  }
}

}  // namespace radish::index
