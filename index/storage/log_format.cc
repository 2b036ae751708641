#include "index/storage/log_format.h"

#include <cstring>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "index/storage/crc32c.h"

namespace radish::index::log_format {
namespace {

uint32_t LoadU32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);  // x86 and arm64 are little-endian
  return v;
}

}  // namespace

std::string FileName(FileKind kind, uint64_t gen) {
  return kind == FileKind::kLog ? absl::StrFormat("wal-%020d.log", gen)
                                : absl::StrFormat("snap-%020d.snap", gen);
}

std::optional<uint64_t> ParseFileName(FileKind kind, absl::string_view name) {
  const absl::string_view prefix = kind == FileKind::kLog ? "wal-" : "snap-";
  const absl::string_view suffix = kind == FileKind::kLog ? ".log" : ".snap";
  if (!absl::StartsWith(name, prefix) || !absl::EndsWith(name, suffix)) {
    return std::nullopt;
  }
  name.remove_prefix(prefix.size());
  name.remove_suffix(suffix.size());
  uint64_t gen;
  if (name.size() != 20 || !absl::SimpleAtoi(name, &gen)) return std::nullopt;
  return gen;
}

void PutU8(std::string* out, uint8_t v) {
  out->push_back(static_cast<char>(v));
}
void PutU32(std::string* out, uint32_t v) {
  out->append(reinterpret_cast<const char*>(&v), 4);
}
void PutU64(std::string* out, uint64_t v) {
  out->append(reinterpret_cast<const char*>(&v), 8);
}
void PutString(std::string* out, absl::string_view s) {
  PutU32(out, static_cast<uint32_t>(s.size()));
  out->append(s.data(), s.size());
}
void PutFloats(std::string* out, const std::vector<float>& v) {
  PutU32(out, static_cast<uint32_t>(v.size()));
  out->append(reinterpret_cast<const char*>(v.data()),
              v.size() * sizeof(float));
}
void PutIdentity(std::string* out,
                 const std::optional<DescriptorIdentity>& id) {
  const bool mean_l1 = !id || id->metric == DistanceMetric::kMeanL1;
  PutU8(out, !id ? 0 : mean_l1 ? 1 : 2);
  if (!id) return;
  PutString(out, id->version);
  PutString(out, id->params);
  PutU32(out, static_cast<uint32_t>(id->g_size));
  PutU32(out, static_cast<uint32_t>(id->l_size));
  if (!mean_l1) PutU8(out, 1);  // the only other metric, L2
}
void PutItem(std::string* out, const DescriptorRecord& r) {
  PutString(out, r.id);
  PutFloats(out, r.descriptor.g);
  PutFloats(out, r.descriptor.l);
  PutString(out, r.metadata);
}

void AppendRecord(RecordType type, absl::string_view payload,
                  std::string* out) {
  const char t = static_cast<char>(type);
  uint32_t crc =
      crc32c::Extend(crc32c::Value(absl::string_view(&t, 1)), payload);
  PutU32(out, static_cast<uint32_t>(payload.size()));
  PutU32(out, crc32c::Mask(crc));
  out->push_back(t);
  out->append(payload.data(), payload.size());
}

RecordReader::Result RecordReader::Next(RecordType* type,
                                        absl::string_view* payload,
                                        std::string* why) {
  if (offset_ == data_.size()) return Result::kEnd;
  const size_t left = data_.size() - offset_;
  if (left < kHeaderSize) {
    *why = absl::StrCat("a record header needs ", kHeaderSize, " bytes, ", left,
                        " remain");
    return Result::kBad;
  }
  const char* p = data_.data() + offset_;
  const uint32_t len = LoadU32(p);
  const uint32_t stored = crc32c::Unmask(LoadU32(p + 4));
  if (len > left - kHeaderSize) {
    *why = absl::StrCat("record length ", len, " exceeds the ",
                        left - kHeaderSize, " bytes that remain");
    return Result::kBad;
  }
  if (len > kMaxRecordBytes) {
    *why = absl::StrCat("record length ", len, " exceeds the limit of ",
                        kMaxRecordBytes);
    return Result::kBad;
  }
  absl::string_view body(p + 8, 1 + len);
  if (crc32c::Value(body) != stored) {
    *why = "checksum mismatch";
    return Result::kBad;
  }
  const uint8_t t = static_cast<uint8_t>(body[0]);
  if (t < 1 || t > 4) {
    *why = absl::StrCat("unknown record type ", t);
    return Result::kMalformed;
  }
  *type = static_cast<RecordType>(t);
  *payload = body.substr(1);
  offset_ += kHeaderSize + len;
  return Result::kRecord;
}

std::optional<size_t> FindIntactRecord(
    absl::string_view data, size_t from,
    absl::FunctionRef<bool(RecordType type, absl::string_view payload)>
        accept) {
  for (size_t at = from; at + kHeaderSize <= data.size(); ++at) {
    const char* p = data.data() + at;
    const uint32_t len = LoadU32(p);
    if (len > data.size() - at - kHeaderSize || len > kMaxRecordBytes) continue;
    const uint8_t t = static_cast<uint8_t>(p[8]);
    if (t < 1 || t > 4) continue;
    const RecordType type = static_cast<RecordType>(t);
    if (!accept(type, absl::string_view(p + kHeaderSize, len))) continue;
    if (crc32c::Value(absl::string_view(p + 8, 1 + len)) ==
        crc32c::Unmask(LoadU32(p + 4))) {
      return at;
    }
  }
  return std::nullopt;
}

bool Decoder::U8(uint8_t* v) {
  if (in_.size() < 1) return false;
  *v = static_cast<uint8_t>(in_[0]);
  in_.remove_prefix(1);
  return true;
}
bool Decoder::U32(uint32_t* v) {
  if (in_.size() < 4) return false;
  *v = LoadU32(in_.data());
  in_.remove_prefix(4);
  return true;
}
bool Decoder::U64(uint64_t* v) {
  if (in_.size() < 8) return false;
  std::memcpy(v, in_.data(), 8);
  in_.remove_prefix(8);
  return true;
}
bool Decoder::String(std::string* s) {
  uint32_t n;
  if (!U32(&n) || in_.size() < n) return false;
  s->assign(in_.data(), n);
  in_.remove_prefix(n);
  return true;
}
bool Decoder::Floats(std::vector<float>* v) {
  uint32_t n;
  if (!U32(&n) || in_.size() / sizeof(float) < n) return false;
  v->resize(n);
  // An empty vector's data() may be null, which memcpy must not see.
  if (n > 0) std::memcpy(v->data(), in_.data(), n * sizeof(float));
  in_.remove_prefix(n * sizeof(float));
  return true;
}
bool Decoder::Identity(std::optional<DescriptorIdentity>* id) {
  uint8_t has;
  if (!U8(&has) || has > 2) return false;
  if (has == 0) {
    id->reset();
    return true;
  }
  DescriptorIdentity d;
  uint32_t g, l;
  if (!String(&d.version) || !String(&d.params) || !U32(&g) || !U32(&l)) {
    return false;
  }
  d.g_size = g;
  d.l_size = l;
  if (has == 2) {
    uint8_t metric;
    if (!U8(&metric) || metric != 1) return false;
    d.metric = DistanceMetric::kL2;
  }
  *id = std::move(d);
  return true;
}
bool Decoder::Item(DescriptorRecord* r) {
  return String(&r->id) && Floats(&r->descriptor.g) &&
         Floats(&r->descriptor.l) && String(&r->metadata);
}

bool Decoder::ItemId(std::string* id) {
  uint32_t n;
  if (!String(id)) return false;
  for (int i = 0; i < 2; ++i) {
    if (!U32(&n) || in_.size() / sizeof(float) < n) return false;
    in_.remove_prefix(n * sizeof(float));
  }
  if (!U32(&n) || in_.size() < n) return false;
  in_.remove_prefix(n);
  return true;
}

absl::StatusOr<DescriptorRecord> DecodeItem(absl::string_view bytes) {
  Decoder d(bytes);
  DescriptorRecord r;
  if (!d.Item(&r) || !d.done()) {
    return absl::DataLossError("a stored item does not decode");
  }
  return r;
}

std::string EncodeBatch(const Batch& b, std::vector<ItemSpan>* spans) {
  std::string out;
  size_t floats = 0;
  for (const auto& r : b.puts)
    floats += r.descriptor.g.size() + r.descriptor.l.size();
  out.reserve(64 + floats * sizeof(float) + b.puts.size() * 64);
  PutU64(&out, b.seq);
  PutIdentity(&out, b.identity);
  PutU32(&out, static_cast<uint32_t>(b.puts.size()));
  if (spans != nullptr) spans->clear();
  for (const auto& r : b.puts) {
    const size_t start = out.size();
    PutItem(&out, r);
    if (spans != nullptr) spans->push_back({start, out.size() - start});
  }
  PutU32(&out, static_cast<uint32_t>(b.deletes.size()));
  for (const auto& id : b.deletes) PutString(&out, id);
  PutU32(&out, static_cast<uint32_t>(b.meta.size()));
  for (const auto& [k, v] : b.meta) {
    PutString(&out, k);
    PutString(&out, v);
  }
  return out;
}

absl::StatusOr<Batch> DecodeBatch(absl::string_view payload,
                                  std::vector<ItemSpan>* spans) {
  Decoder d(payload);
  Batch b;
  uint32_t n;
  auto bad = [](absl::string_view what) {
    return absl::DataLossError(
        absl::StrCat("a checksummed batch does not decode (", what,
                     "); the file was written by another format version?"));
  };
  if (!d.U64(&b.seq) || !d.Identity(&b.identity)) return bad("header");
  // Counts are bounded by the payload so a bad one cannot allocate wildly.
  if (!d.U32(&n) || n > payload.size()) return bad("put count");
  b.puts.resize(n);
  if (spans != nullptr) spans->clear();
  for (auto& r : b.puts) {
    if (spans != nullptr) {
      const size_t start = payload.size() - d.remaining();
      if (!d.ItemId(&r.id)) return bad("item");
      spans->push_back({start, payload.size() - d.remaining() - start});
    } else if (!d.Item(&r)) {
      return bad("item");
    }
  }
  if (!d.U32(&n) || n > payload.size()) return bad("delete count");
  b.deletes.resize(n);
  for (auto& id : b.deletes) {
    if (!d.String(&id)) return bad("deleted id");
  }
  if (!d.U32(&n) || n > payload.size()) return bad("meta count");
  b.meta.resize(n);
  for (auto& [k, v] : b.meta) {
    if (!d.String(&k) || !d.String(&v)) return bad("meta entry");
  }
  if (!d.done()) return bad("trailing bytes");
  return b;
}

}  // namespace radish::index::log_format
