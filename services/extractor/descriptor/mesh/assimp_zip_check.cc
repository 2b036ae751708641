#include "services/extractor/descriptor/mesh/assimp_zip_check.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <optional>
#include <set>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"

namespace radish {
namespace {

constexpr uint32_t kEndOfDirectory = 0x06054b50;
constexpr uint32_t kZip64Locator = 0x07064b50;
constexpr uint32_t kZip64EndOfDirectory = 0x06064b50;
constexpr uint32_t kDirectoryEntry = 0x02014b50;
constexpr uint32_t kLocalHeader = 0x04034b50;

// Little-endian reads that fail past the end instead of reading it.
class Bytes {
 public:
  explicit Bytes(std::string_view b) : b_(b) {}
  size_t size() const { return b_.size(); }
  std::optional<uint64_t> Get(uint64_t at, int width) const {
    if (at > b_.size() || b_.size() - at < static_cast<uint64_t>(width)) {
      return std::nullopt;
    }
    uint64_t v = 0;
    for (int i = width - 1; i >= 0; --i) {
      v = (v << 8) | static_cast<unsigned char>(b_[at + i]);
    }
    return v;
  }
  std::string_view Sub(uint64_t at, uint64_t n) const {
    return b_.substr(at, n);
  }

 private:
  std::string_view b_;
};

absl::Status Damaged(absl::string_view what) {
  return absl::InvalidArgumentError(
      absl::StrCat("the zip package is damaged: ", what));
}

// Where the central directory is and how many entries it holds.
struct Directory {
  uint64_t offset = 0, size = 0, entries = 0;
};

absl::StatusOr<Directory> FindDirectory(const Bytes& b) {
  // The end record is 22 bytes and may be followed by a comment of up to
  // 65535: search backwards for its signature.
  if (b.size() < 22) return Damaged("no end of central directory record");
  const uint64_t lowest = b.size() > 22 + 65535 ? b.size() - 22 - 65535 : 0;
  std::optional<uint64_t> end;
  for (uint64_t at = b.size() - 22 + 1; at-- > lowest;) {
    if (b.Get(at, 4) == kEndOfDirectory) {
      end = at;
      break;
    }
  }
  if (!end) return Damaged("no end of central directory record");
  Directory d{*b.Get(*end + 16, 4), *b.Get(*end + 12, 4), *b.Get(*end + 10, 2)};
  // Where the directory must end: minizip takes any gap before this record
  // for data prepended to the archive and shifts every offset by it.
  uint64_t directory_end = *end;
  if (d.offset == 0xffffffff || d.size == 0xffffffff || d.entries == 0xffff) {
    if (*end < 20 || b.Get(*end - 20, 4) != kZip64Locator) {
      return Damaged("a zip64 end record is announced but missing");
    }
    const uint64_t at = *b.Get(*end - 20 + 8, 8);
    if (b.Get(at, 4) != kZip64EndOfDirectory || !b.Get(at + 48, 8)) {
      return Damaged("the zip64 end of central directory record is missing");
    }
    d = {*b.Get(at + 48, 8), *b.Get(at + 40, 8), *b.Get(at + 32, 8)};
    directory_end = at;
  }
  if (d.offset > b.size() || b.size() - d.offset < d.size) {
    return Damaged("the central directory lies past the end of the file");
  }
  if (d.offset + d.size != directory_end) {
    return Damaged(
        "the central directory does not end where its end record "
        "starts");
  }
  return d;
}

// The CRC-32 of the entry's data once extracted to `size` bytes, or an error
// when it cannot be; the bytes go to *kept when it is not null.
absl::StatusOr<uint32_t> ExtractedCrc(std::string_view data, int method,
                                      uint64_t size, std::string* kept) {
  if (method == 0) {
    if (data.size() != size) return Damaged("a stored entry's sizes differ");
    if (kept != nullptr) kept->assign(data);
    uLong crc = crc32(0L, Z_NULL, 0);
    for (size_t at = 0; at < data.size(); at += 1 << 30) {
      const size_t n = std::min<size_t>(data.size() - at, 1 << 30);
      crc = crc32(crc, reinterpret_cast<const Bytef*>(data.data() + at),
                  static_cast<uInt>(n));
    }
    return static_cast<uint32_t>(crc);
  }
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) {
    return absl::ResourceExhaustedError("zlib cannot start inflating");
  }
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(std::min<size_t>(data.size(), 1u << 30));
  std::string out(1 << 16, '\0');
  uLong crc = crc32(0L, Z_NULL, 0);
  uint64_t produced = 0;
  int rc = Z_OK;
  while (produced < size && rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out =
        static_cast<uInt>(std::min<uint64_t>(out.size(), size - produced));
    const uInt asked = z.avail_out;
    rc = inflate(&z, Z_NO_FLUSH);
    const uInt got = asked - z.avail_out;
    crc = crc32(crc, reinterpret_cast<const Bytef*>(out.data()), got);
    if (kept != nullptr) kept->append(out.data(), got);
    produced += got;
    if (got == 0 && rc == Z_OK) rc = Z_BUF_ERROR;  // no progress: input cut
  }
  inflateEnd(&z);
  if (produced != size || (rc != Z_OK && rc != Z_STREAM_END)) {
    return Damaged("a deflated entry does not inflate to its size");
  }
  return static_cast<uint32_t>(crc);
}

// assimp's names for archive entries (ZipArchiveIOSystem): backslashes as
// slashes, leading dots and slashes dropped.
std::string Simplified(std::string_view name) {
  std::string out(name);
  std::replace(out.begin(), out.end(), '\\', '/');
  out.erase(0, std::min(out.size(), out.find_first_not_of("./")));
  return out;
}

// The value of attribute `name` in one XML start tag, "" when absent.
std::string Attribute(std::string_view tag, std::string_view name) {
  for (size_t at = tag.find(name); at != std::string_view::npos;
       at = tag.find(name, at + 1)) {
    if (at == 0 || !std::isspace(static_cast<unsigned char>(tag[at - 1]))) {
      continue;
    }
    size_t q = at + name.size();
    while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) {
      ++q;
    }
    if (q >= tag.size() || tag[q] != '=') continue;
    ++q;
    while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) {
      ++q;
    }
    if (q >= tag.size() || (tag[q] != '"' && tag[q] != '\'')) continue;
    const size_t end = tag.find(tag[q], q + 1);
    if (end == std::string_view::npos) return {};
    return std::string(tag.substr(q + 1, end - q - 1));
  }
  return {};
}

// The part the package's root relationship (_rels/.rels, type 3dmodel)
// names, as assimp will look it up; "" when there is none.
std::string RootModelPart(std::string_view rels) {
  constexpr std::string_view kType =
      "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";
  for (size_t at = rels.find("<Relationship"); at != std::string_view::npos;
       at = rels.find("<Relationship", at + 1)) {
    const size_t end = rels.find('>', at);
    if (end == std::string_view::npos) break;
    const std::string_view tag = rels.substr(at, end - at);
    if (Attribute(tag, "Type") == kType) {
      return Simplified(Attribute(tag, "Target"));
    }
  }
  return {};
}

}  // namespace

absl::Status CheckThreeMfPackage(std::string_view bytes,
                                 uint64_t max_inflated_bytes) {
  const Bytes b(bytes);
  absl::StatusOr<Directory> d = FindDirectory(b);
  if (!d.ok()) return d.status();
  uint64_t at = d->offset;
  const uint64_t end = d->offset + d->size;
  uint64_t inflated = 0;
  std::string rels;
  bool has_rels = false;
  std::set<std::string> parts;  // entries assimp maps: those not empty
  for (uint64_t i = 0; i < d->entries; ++i) {
    if (at + 46 > end || b.Get(at, 4) != kDirectoryEntry) {
      return Damaged(absl::StrCat("central directory entry ", i, " of ",
                                  d->entries, " is missing"));
    }
    const uint64_t flags = *b.Get(at + 8, 2), method = *b.Get(at + 10, 2);
    const uint32_t crc = static_cast<uint32_t>(*b.Get(at + 16, 4));
    uint64_t packed = *b.Get(at + 20, 4), size = *b.Get(at + 24, 4);
    const uint64_t name_size = *b.Get(at + 28, 2), extra = *b.Get(at + 30, 2),
                   comment = *b.Get(at + 32, 2);
    uint64_t local = *b.Get(at + 42, 4);
    if (at + 46 + name_size + extra + comment > end) {
      return Damaged(absl::StrCat("central directory entry ", i, " is cut"));
    }
    const std::string name(b.Sub(at + 46, name_size));
    // Zip64: the sizes and offset that are 0xffffffff follow in the extra
    // field with id 1, in this order.
    for (uint64_t e = at + 46 + name_size; e + 4 <= at + 46 + name_size + extra;
         e += 4 + *b.Get(e + 2, 2)) {
      if (*b.Get(e, 2) != 1) continue;
      uint64_t v = e + 4;
      for (uint64_t* field : {&size, &packed, &local}) {
        if (*field != 0xffffffff) continue;
        if (!b.Get(v, 8)) return Damaged("a zip64 extra field is cut");
        *field = *b.Get(v, 8);
        v += 8;
      }
      break;
    }
    const std::string entry = absl::StrCat("entry \"", name, "\"");
    if (flags & 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("zip ", entry, " is encrypted"));
    }
    if (method != 0 && method != 8) {
      return absl::InvalidArgumentError(
          absl::StrCat("zip ", entry, " uses compression method ", method,
                       ", not stored (0) or deflate (8)"));
    }
    if (b.Get(local, 4) != kLocalHeader || !b.Get(local + 28, 2)) {
      return Damaged(absl::StrCat(entry, " has no local header"));
    }
    // minizip's coherency check: the local header agrees with the directory
    // (sizes and CRC unless a data descriptor follows; 0xffffffff: zip64).
    const auto agrees = [&](uint64_t offset, uint64_t want) {
      const uint64_t v = *b.Get(local + offset, 4);
      return v == 0xffffffff || v == want || (flags & 8) != 0;
    };
    if (*b.Get(local + 8, 2) != method || *b.Get(local + 26, 2) != name_size ||
        !agrees(14, crc) || !agrees(18, packed) || !agrees(22, size)) {
      return Damaged(
          absl::StrCat(entry, "'s local header disagrees with the directory"));
    }
    const uint64_t data =
        local + 30 + *b.Get(local + 26, 2) + *b.Get(local + 28, 2);
    if (data > b.size() || b.size() - data < packed) {
      return Damaged(absl::StrCat(entry, " runs past the end of the file"));
    }
    inflated += size;
    if (inflated > max_inflated_bytes) {
      return absl::InvalidArgumentError(
          absl::StrCat("the zip package inflates to over ", max_inflated_bytes,
                       " bytes, the limit"));
    }
    const bool is_rels = Simplified(name) == "_rels/.rels";
    has_rels = has_rels || is_rels;
    if (size > 0) parts.insert(Simplified(name));
    absl::StatusOr<uint32_t> got =
        ExtractedCrc(b.Sub(data, packed), static_cast<int>(method), size,
                     is_rels ? &rels : nullptr);
    if (!got.ok()) {
      return absl::Status(
          got.status().code(),
          absl::StrCat(got.status().message(), " (", entry, ")"));
    }
    if (*got != crc) {
      return Damaged(absl::StrCat(entry, " fails its CRC-32 check"));
    }
    at += 46 + name_size + extra + comment;
  }
  // assimp asserts (aborts) when the root relationship names a part the
  // archive does not hold.
  if (has_rels) {
    const std::string root = RootModelPart(rels);
    if (root.empty()) {
      return absl::InvalidArgumentError(
          "the 3MF package's _rels/.rels names no 3D model part");
    }
    if (root.find("..") != std::string::npos || parts.count(root) == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("the 3MF package's root relationship names \"", root,
                       "\", which the archive does not hold"));
    }
  }
  return absl::OkStatus();
}

}  // namespace radish
