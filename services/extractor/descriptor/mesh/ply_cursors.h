// The two ways ply_reader.cc walks a PLY body: ASCII tokens and binary
// values of either byte order. Both read one value at a time, say whether it
// was there (kEnd: the data ran out, kBad: it is not a number of the kind
// asked for) and never read past the end. Internal to the PLY reader.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_CURSORS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_CURSORS_H_

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/ply_header.h"
#include "services/extractor/descriptor/mesh/text_scan.h"

namespace radish::mesh_internal {

enum class Got { kOk, kEnd, kBad };

// Whitespace-separated tokens: a record may span lines or share one (PLY
// says one per line; readers in the wild do not insist, nor does this one).
class AsciiCursor {
 public:
  static constexpr bool kText = true;

  AsciiCursor(std::string_view bytes, size_t pos)
      : bytes_(bytes),
        p_(bytes.data() + pos),
        end_(bytes.data() + bytes.size()) {}

  // Any number as written (the declared type plays no part).
  Got Number(PlyType, double* out) {
    if (!Token()) return Got::kEnd;
    const char* first = token_;
    if (*first == '+' && first + 1 < end_ && first[1] != '-') ++first;
    const auto [last, ec] = std::from_chars(first, end_, *out);
    if (last == first || !Ends(last)) return Got::kBad;
    p_ = last;
    if (ec == std::errc::result_out_of_range) {
      // Overflow becomes +-inf, underflow a denormal or zero, as strtod does.
      *out = std::strtod(std::string(first, last).c_str(), nullptr);
    } else if (ec != std::errc()) {
      return Got::kBad;
    }
    return Got::kOk;
  }

  // A list count or index: an integer ("3.0", which some writers emit for
  // every type, is taken too).
  Got Integer(PlyType type, int64_t* out) {
    if (!Token()) return Got::kEnd;
    const char* first = token_;
    if (*first == '+' && first + 1 < end_ && first[1] != '-') ++first;
    const auto [last, ec] = std::from_chars(first, end_, *out);
    if (ec == std::errc() && Ends(last)) {
      p_ = last;
      return Got::kOk;
    }
    double d;
    if (Number(type, &d) != Got::kOk || !(std::abs(d) < 0x1p62) ||
        d != std::floor(d)) {
      p_ = token_;
      return Got::kBad;
    }
    *out = static_cast<int64_t>(d);
    return Got::kOk;
  }

  Got Skip(PlyType) {
    if (!Token()) return Got::kEnd;
    while (p_ < end_ && !IsAsciiBlank(*p_)) ++p_;
    return Got::kOk;
  }

  // Blanks skipped; whether anything is left.
  bool AtEnd() {
    while (p_ < end_ && IsAsciiBlank(*p_)) ++p_;
    return p_ == end_;
  }
  // Each value takes at least two bytes (a digit and a blank) but the last.
  uint64_t RoomFor(PlyType) const { return (end_ - p_ + 1) / 2; }
  uint64_t remaining() const { return end_ - p_; }
  size_t pos() const { return p_ - bytes_.data(); }
  // Where the last value read (or failed) starts, for messages.
  std::string Where() const {
    return absl::StrCat("on line ", LineOf(bytes_, token_ - bytes_.data()));
  }
  // The last token, for messages.
  std::string Shown() const { return TokenAt(bytes_, token_ - bytes_.data()); }

 private:
  static bool IsAsciiBlank(char c) {
    return c == ' ' || (c >= '\t' && c <= '\r');
  }
  bool Ends(const char* p) const { return p == end_ || IsAsciiBlank(*p); }
  // Moves to the next token; false at the end of the data.
  bool Token() {
    while (p_ < end_ && IsAsciiBlank(*p_)) ++p_;
    token_ = p_;
    return p_ < end_;
  }

  std::string_view bytes_;
  const char* p_;
  const char* end_;
  const char* token_ = p_;
};

// Values of the declared types, in the file's byte order.
template <bool kSwap>
class BinaryCursor {
 public:
  static constexpr bool kText = false;

  BinaryCursor(std::string_view bytes, size_t pos)
      : bytes_(bytes),
        p_(bytes.data() + pos),
        end_(bytes.data() + bytes.size()) {}

  Got Number(PlyType type, double* out) {
    const size_t size = PlyTypeSize(type);
    if (static_cast<size_t>(end_ - p_) < size) return Got::kEnd;
    token_ = p_;
    *out = Load(type, p_);
    p_ += size;
    return Got::kOk;
  }

  Got Integer(PlyType type, int64_t* out) {
    const size_t size = PlyTypeSize(type);
    if (static_cast<size_t>(end_ - p_) < size) return Got::kEnd;
    token_ = p_;
    if (PlyTypeIsInteger(type)) {
      *out = LoadInteger(type, p_);
    } else {
      const double d = Load(type, p_);
      if (!(std::abs(d) < 0x1p62) || d != std::floor(d)) return Got::kBad;
      *out = static_cast<int64_t>(d);
    }
    p_ += size;
    return Got::kOk;
  }

  Got Skip(PlyType type) {
    const size_t size = PlyTypeSize(type);
    if (static_cast<size_t>(end_ - p_) < size) return Got::kEnd;
    p_ += size;
    return Got::kOk;
  }

  bool AtEnd() const { return p_ == end_; }
  // The bytes left and a move past some of them, for fast paths that read
  // whole records; `n` must not exceed remaining().
  const char* data() const { return p_; }
  void Advance(size_t n) { p_ += n; }
  uint64_t RoomFor(PlyType type) const {
    return (end_ - p_) / PlyTypeSize(type);
  }
  uint64_t remaining() const { return end_ - p_; }
  size_t pos() const { return p_ - bytes_.data(); }
  std::string Where() const {
    return absl::StrCat("at byte ", token_ - bytes_.data());
  }
  std::string Shown() const { return HexAt(token_); }

  // Raw values, for the vertex fast path.
  template <typename T>
  static T Raw(const char* p) {
    using U = std::conditional_t<
        sizeof(T) == 1, uint8_t,
        std::conditional_t<
            sizeof(T) == 2, uint16_t,
            std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
    U u;
    std::memcpy(&u, p, sizeof(U));
    if constexpr (kSwap && sizeof(U) == 2) u = __builtin_bswap16(u);
    if constexpr (kSwap && sizeof(U) == 4) u = __builtin_bswap32(u);
    if constexpr (kSwap && sizeof(U) == 8) u = __builtin_bswap64(u);
    return std::bit_cast<T>(u);
  }

  static double Load(PlyType type, const char* p) {
    switch (type) {
      case PlyType::kFloat32:
        return Raw<float>(p);
      case PlyType::kFloat64:
        return Raw<double>(p);
      default:
        return static_cast<double>(LoadInteger(type, p));
    }
  }

  static int64_t LoadInteger(PlyType type, const char* p) {
    switch (type) {
      case PlyType::kInt8:
        return Raw<int8_t>(p);
      case PlyType::kUint8:
        return Raw<uint8_t>(p);
      case PlyType::kInt16:
        return Raw<int16_t>(p);
      case PlyType::kUint16:
        return Raw<uint16_t>(p);
      case PlyType::kInt32:
        return Raw<int32_t>(p);
      case PlyType::kUint32:
        return Raw<uint32_t>(p);
      case PlyType::kFloat32:
      case PlyType::kFloat64:
        break;  // not integers: Integer() converts them with a check
    }
    return 0;
  }

 private:
  std::string HexAt(const char* p) const {
    const size_t n = std::min<size_t>(8, end_ - p);
    return absl::StrCat("bytes ", absl::BytesToHexString(AsAbsl({p, n})));
  }

  std::string_view bytes_;
  const char* p_;
  const char* end_;
  const char* token_ = p_;
};

}  // namespace radish::mesh_internal

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_CURSORS_H_
