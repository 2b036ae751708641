#include "clients/radish/export_format.h"

#include <cstring>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace radish::cli {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
// Magic (6), version (2), header length (2), then the header padded so the
// data start at byte 128: room for any row count a uint64 holds.
constexpr size_t kHeaderBytes = 128;

std::string Header(uint64_t rows, size_t cols) {
  std::string dict = absl::StrCat("{'descr': '<f4', 'fortran_order': False, ",
                                  "'shape': (", rows, ", ", cols, "), }");
  std::string h(kMagic, 6);
  h += '\x01';
  h += '\x00';
  const uint16_t len = kHeaderBytes - 10;
  h += static_cast<char>(len & 0xff);
  h += static_cast<char>(len >> 8);
  h += dict;
  h.append(kHeaderBytes - 1 - h.size(), ' ');
  h += '\n';
  return h;
}

}  // namespace

absl::StatusOr<NpyWriter> NpyWriter::Open(const std::string& path,
                                          size_t cols) {
  NpyWriter w(path, cols);
  w.out_.open(path, std::ios::binary | std::ios::trunc);
  if (!w.out_) return absl::InvalidArgumentError("cannot write " + path);
  if (absl::Status s = w.WriteHeader(); !s.ok()) return s;
  return w;
}

absl::Status NpyWriter::WriteHeader() {
  out_.seekp(0);
  const std::string h = Header(rows_, cols_);
  out_.write(h.data(), static_cast<std::streamsize>(h.size()));
  if (!out_) return absl::DataLossError("cannot write " + path_);
  return absl::OkStatus();
}

absl::Status NpyWriter::Append(const float* values) {
  out_.seekp(0, std::ios::end);
  out_.write(reinterpret_cast<const char*>(values),
             static_cast<std::streamsize>(cols_ * sizeof(float)));
  if (!out_) return absl::DataLossError("cannot write " + path_);
  ++rows_;
  return absl::OkStatus();
}

absl::Status NpyWriter::Close() {
  if (absl::Status s = WriteHeader(); !s.ok()) return s;
  out_.close();
  if (!out_) return absl::DataLossError("cannot write " + path_);
  return absl::OkStatus();
}

absl::StatusOr<NpyReader> NpyReader::Open(const std::string& path) {
  NpyReader r(path);
  r.in_.open(path, std::ios::binary);
  if (!r.in_) return absl::InvalidArgumentError("cannot read " + path);
  auto bad = [&](absl::string_view why) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, " is not a radish export array: ", why));
  };
  char start[10];
  if (!r.in_.read(start, 10) || std::memcmp(start, kMagic, 6) != 0) {
    return bad("no NPY magic");
  }
  size_t len = static_cast<unsigned char>(start[8]) |
               (static_cast<size_t>(static_cast<unsigned char>(start[9])) << 8);
  if (start[6] == 2) {  // version 2.0: a 4-byte length
    char more[2];
    if (!r.in_.read(more, 2)) return bad("a truncated header");
    len |= (static_cast<size_t>(static_cast<unsigned char>(more[0])) << 16) |
           (static_cast<size_t>(static_cast<unsigned char>(more[1])) << 24);
  } else if (start[6] != 1) {
    return bad("NPY version 1.0 or 2.0 expected");
  }
  if (len > (1 << 20)) return bad("a header over 1 MiB");
  std::string dict(len, '\0');
  if (!r.in_.read(dict.data(), static_cast<std::streamsize>(len))) {
    return bad("a truncated header");
  }
  if (dict.find("'descr': '<f4'") == std::string::npos) {
    return bad("float32 ('<f4') values expected");
  }
  if (dict.find("'fortran_order': False") == std::string::npos) {
    return bad("C order expected");
  }
  const size_t shape = dict.find("'shape': (");
  if (shape == std::string::npos) return bad("no shape");
  const size_t close = dict.find(')', shape);
  std::vector<std::string> dims = absl::StrSplit(
      dict.substr(shape + 10, close - shape - 10), ',', absl::SkipWhitespace());
  uint64_t cols = 0;
  if (dims.size() != 2 ||
      !absl::SimpleAtoi(absl::StripAsciiWhitespace(dims[0]), &r.rows_) ||
      !absl::SimpleAtoi(absl::StripAsciiWhitespace(dims[1]), &cols)) {
    return bad("a 2-D shape (rows, cols) expected");
  }
  r.cols_ = static_cast<size_t>(cols);
  // The data must all be there.
  const std::streampos data = r.in_.tellg();
  r.in_.seekg(0, std::ios::end);
  const uint64_t have = static_cast<uint64_t>(r.in_.tellg() - data);
  if (have < r.rows_ * r.cols_ * sizeof(float)) {
    return bad(absl::StrCat("its header says ", r.rows_, " x ", r.cols_,
                            " values but the file holds ", have / 4));
  }
  r.in_.seekg(data);
  return r;
}

absl::Status NpyReader::Next(std::vector<float>* row) {
  if (read_ == rows_) return absl::OutOfRangeError("no more rows");
  row->resize(cols_);
  if (!in_.read(reinterpret_cast<char*>(row->data()),
                static_cast<std::streamsize>(cols_ * sizeof(float)))) {
    return absl::DataLossError("cannot read " + path_);
  }
  ++read_;
  return absl::OkStatus();
}

}  // namespace radish::cli
