// The byte layout shared by the log store's write-ahead log and snapshots
// (log_store.h documents the files in prose). Little-endian fixed-width
// integers throughout.
//
//   record  := length:u32  masked_crc32c:u32  type:u8  payload[length]
//              crc covers type and payload
//   string  := n:u32 bytes[n]
//   floats  := n:u32 float32[n]
//   item    := id:string  G:floats  L:floats  metadata:string
//   identity:= has:u8 [version:string params:string g_size:u32 l_size:u32
//               [metric:u8 when has = 2]]
//              has: 0 none, 1 an identity compared by mean L1 (the only kind
//              before metrics existed, so older files read unchanged), 2 one
//              followed by its metric (1 = L2); mean-L1 identities are
//              still written with has = 1.
//
// Record types and payloads:
//   kBatch (1)      seq:u64 identity n:u32 item[n] m:u32 deleted_id:string[m]
//                   k:u32 (key:string value:string)[k]
//   kSnapHeader (2) last_seq:u64 identity k:u32 (key value)[k] count:u64
//   kSnapItems (3)  n:u32 item[n]
//   kSnapEnd (4)    count:u64
#ifndef RADISH_INDEX_STORAGE_LOG_FORMAT_H_
#define RADISH_INDEX_STORAGE_LOG_FORMAT_H_

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/descriptor_record.h"

namespace radish::index::log_format {

inline constexpr absl::string_view kLogMagic("RDWAL\0\0\1", 8);
inline constexpr absl::string_view kSnapMagic("RDSNP\0\0\1", 8);
inline constexpr size_t kHeaderSize = 9;
// A length above this is corruption, not a record.
inline constexpr uint32_t kMaxRecordBytes = 1u << 30;

enum class RecordType : uint8_t {
  kBatch = 1,
  kSnapHeader = 2,
  kSnapItems = 3,
  kSnapEnd = 4,
};

// File names in a data directory: wal-<gen>.log and snap-<gen>.snap, the
// generation as 20 decimal digits (docs/storage_format.md).
enum class FileKind { kLog, kSnapshot };
// Held (flock) by the store that has the directory open; names its pid.
inline constexpr absl::string_view kLockFileName = "LOCK";
std::string FileName(FileKind kind, uint64_t gen);
// The generation of a file called `name` of that kind, or nullopt.
std::optional<uint64_t> ParseFileName(FileKind kind, absl::string_view name);

// Appends a framed record to *out.
void AppendRecord(RecordType type, absl::string_view payload, std::string* out);

// Reads framed records from a buffer, stopping at the first one that is not
// intact.
class RecordReader {
 public:
  explicit RecordReader(absl::string_view data, size_t offset)
      : data_(data), offset_(offset) {}

  enum class Result {
    kRecord,  // *type and *payload are set (payload points into the buffer)
    kEnd,     // clean end of data
    // Cut short by the end of the data, or failing its checksum: bytes that
    // did not reach the disk whole, as an interrupted append leaves.
    kBad,
    // The checksum holds but the record is impossible (an unknown type):
    // written so, never a torn write.
    kMalformed,
  };
  // After kBad and kMalformed, *why says what is wrong at offset().
  Result Next(RecordType* type, absl::string_view* payload, std::string* why);
  // Offset of the next unread record (the valid prefix's end after kBad).
  size_t offset() const { return offset_; }

 private:
  absl::string_view data_;
  size_t offset_;
};

// The first offset at or after `from` where a complete record with a good
// checksum starts and `accept(type, payload)` holds: whether anything intact
// follows damage, and where to resume past it. `accept` runs before the
// checksum is computed, so it should be cheap and selective.
std::optional<size_t> FindIntactRecord(
    absl::string_view data, size_t from,
    absl::FunctionRef<bool(RecordType type, absl::string_view payload)> accept);

// Field encoders and a bounds-checked decoder.
void PutU8(std::string* out, uint8_t v);
void PutU32(std::string* out, uint32_t v);
void PutU64(std::string* out, uint64_t v);
void PutString(std::string* out, absl::string_view s);
void PutFloats(std::string* out, const std::vector<float>& v);
void PutIdentity(std::string* out, const std::optional<DescriptorIdentity>& id);
// The item's id, G, L and metadata (not its version: the identity is stored
// once per store).
void PutItem(std::string* out, const DescriptorRecord& r);

class Decoder {
 public:
  explicit Decoder(absl::string_view in) : in_(in) {}
  bool U8(uint8_t* v);
  bool U32(uint32_t* v);
  bool U64(uint64_t* v);
  bool String(std::string* s);
  bool Floats(std::vector<float>* v);
  bool Identity(std::optional<DescriptorIdentity>* id);
  bool Item(DescriptorRecord* r);
  // Reads an item's id and skips its floats and metadata.
  bool ItemId(std::string* id);
  bool done() const { return in_.empty(); }
  size_t remaining() const { return in_.size(); }

 private:
  absl::string_view in_;
};

// A decoded kBatch payload.
struct Batch {
  uint64_t seq = 0;
  std::optional<DescriptorIdentity> identity;
  std::vector<DescriptorRecord> puts;  // version/params left empty
  std::vector<std::string> deletes;
  std::vector<std::pair<std::string, std::string>> meta;
};
// Where one item's bytes (id, G, L, metadata as PutItem writes them) lie
// within a payload.
struct ItemSpan {
  size_t offset = 0;
  size_t length = 0;
};
// With `spans`, also reports each put's span in the payload.
std::string EncodeBatch(const Batch& b, std::vector<ItemSpan>* spans = nullptr);
// With `spans`, the puts carry only their ids (no floats are decoded) and
// *spans their spans in the payload.
absl::StatusOr<Batch> DecodeBatch(absl::string_view payload,
                                  std::vector<ItemSpan>* spans = nullptr);
// Decodes exactly one item (its bytes as ItemSpan locates them).
absl::StatusOr<DescriptorRecord> DecodeItem(absl::string_view bytes);

}  // namespace radish::index::log_format

#endif  // RADISH_INDEX_STORAGE_LOG_FORMAT_H_
