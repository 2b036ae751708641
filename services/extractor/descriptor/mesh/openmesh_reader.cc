#include "services/extractor/descriptor/mesh/openmesh_reader.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <exception>
#include <istream>
#include <limits>
#include <mutex>
#include <optional>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include "OpenMesh/Core/IO/IOManager.hh"
#include "OpenMesh/Core/IO/Options.hh"
#include "OpenMesh/Core/IO/importer/BaseImporter.hh"
#include "OpenMesh/Core/System/omstream.hh"
#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/openmesh_headers.h"
#include "services/extractor/descriptor/mesh/text_scan.h"

namespace radish {
namespace {

using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;
using OpenMesh::IO::BaseImporter;

// Thrown by the importer to stop an OpenMesh reader at the first error: the
// readers loop over the counts their header announced and have no other way
// to be stopped. Caught in ReadMeshWithOpenMesh; never leaves this file.
struct AbortRead {};

// Serves `head` and then `body` as one read-only stream, so a rewritten
// header could precede the original bytes without copying them (PLY needs
// none: its head is empty). Positions are
// absolute over head + body.
class TwoPartStreambuf final : public std::streambuf {
 public:
  TwoPartStreambuf(std::string_view head, std::string_view body)
      : head_(head), body_(body) {
    SetPosition(0);
  }

  size_t Position() const {
    return in_body_ ? head_.size() + (gptr() - eback()) : gptr() - eback();
  }
  size_t size() const { return head_.size() + body_.size(); }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    if (!in_body_ && !body_.empty()) {
      SetPosition(head_.size());
      return traits_type::to_int_type(*gptr());
    }
    return traits_type::eof();
  }

  pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                   std::ios_base::openmode which) override {
    off_type base = 0;
    if (dir == std::ios_base::cur) base = static_cast<off_type>(Position());
    if (dir == std::ios_base::end) base = static_cast<off_type>(size());
    return seekpos(pos_type(base + off), which);
  }

  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    const off_type target = pos;
    if (!(which & std::ios_base::in) || target < 0 ||
        static_cast<size_t>(target) > size()) {
      return pos_type(off_type(-1));
    }
    SetPosition(static_cast<size_t>(target));
    return pos;
  }

 private:
  // setg wants char*; the buffer is only ever read.
  static char* Mutable(const char* p) { return const_cast<char*>(p); }

  void SetPosition(size_t pos) {
    if (pos < head_.size() || body_.empty()) {
      in_body_ = false;
      const char* b = head_.data();
      setg(Mutable(b), Mutable(b + std::min(pos, head_.size())),
           Mutable(b + head_.size()));
    } else {
      in_body_ = true;
      const char* b = body_.data();
      setg(Mutable(b), Mutable(b + (pos - head_.size())),
           Mutable(b + body_.size()));
    }
  }

  std::string_view head_;
  std::string_view body_;
  bool in_body_ = false;
};

// Collects vertices and fan-triangulated faces; checks as it goes (see the
// header). `bytes` are the original input and `body_start` the offset in it
// where the stream's body part begins, so messages can point at lines.
class FaceListImporter final : public BaseImporter {
 public:
  FaceListImporter(const std::istream& in, const TwoPartStreambuf& buf,
                   std::string_view bytes, size_t body_start,
                   absl::string_view format_name, const MeshLimits& limits)
      : in_(in),
        buf_(buf),
        bytes_(bytes),
        body_start_(body_start),
        format_(format_name),
        limits_(limits) {}

  // --- What OFF and PLY readers call. ---
  void reserve(unsigned int n_vertices, unsigned int /*n_edges*/,
               unsigned int n_faces) override {
    announced_vertices_ = n_vertices;
    announced_faces_ = n_faces;
    if (n_faces > limits_.max_faces) {
      Fail(absl::StrCat(format_, " header announces ", n_faces,
                        " faces, over the limit of ", limits_.max_faces,
                        " triangles"));
    }
    // Every vertex takes at least 3 bytes and every face 4, even in binary:
    // a larger count is a truncated or corrupt file, and must not be
    // allocated.
    const uint64_t least = 3ull * n_vertices + 4ull * n_faces;
    if (least > bytes_.size()) {
      Fail(absl::StrCat(format_, " header announces ", n_vertices,
                        " vertices and ", n_faces, " faces, more than the ",
                        bytes_.size(), "-byte input can hold (truncated?)"));
    }
    mesh_.vertices.reserve(n_vertices);
    mesh_.triangles.reserve(n_faces);
  }

  VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    ++points_;
    return AddVertex(p[0], p[1], p[2]);
  }
  VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    ++points_;
    return AddVertex(p[0], p[1], p[2]);
  }
  // PLY adds the vertex first and sets its point once read.
  VertexHandle add_vertex() override { return AddVertex(0, 0, 0); }
  void set_point(VertexHandle vh, const OpenMesh::Vec3f& p) override {
    const int i = vh.idx();
    if (i < 0 || static_cast<size_t>(i) >= mesh_.vertices.size()) {
      Fail(absl::StrCat(format_, " reader set the point of vertex ", i,
                        ", which does not exist"));
    }
    mesh_.vertices[i] = {p[0], p[1], p[2]};
    ++points_;
  }

  FaceHandle add_face(const VHandles& handles) override {
    const uint64_t face = mesh_.source_faces;
    if (handles.size() < 3) {
      Fail(absl::StrCat(format_, " face ", face, " has ", handles.size(),
                        " vertices; a face needs at least 3"));
    }
    // The vertex element comes first in every OFF and in PLY as written in
    // practice; an announced count covers any order.
    const uint64_t n = std::max<uint64_t>(announced_vertices_.value_or(0),
                                          mesh_.vertices.size());
    for (const VertexHandle& h : handles) {
      if (h.idx() < 0 || static_cast<uint64_t>(h.idx()) >= n) {
        Fail(absl::StrCat("face ", face, " refers to vertex ", h.idx(), " of ",
                          n));
      }
    }
    triangle_count_ += handles.size() - 2;
    // Past the limit, only count: the final message gives the total.
    if (triangle_count_ <= limits_.max_faces) {
      const uint32_t v0 = handles[0].idx();
      for (size_t i = 1; i + 1 < handles.size(); ++i) {
        mesh_.triangles.push_back(
            {v0, static_cast<uint32_t>(handles[i].idx()),
             static_cast<uint32_t>(handles[i + 1].idx())});
      }
    }
    ++mesh_.source_faces;
    return FaceHandle(static_cast<int>(
        std::min<uint64_t>(face, std::numeric_limits<int>::max())));
  }

  size_t n_vertices() const override { return mesh_.vertices.size(); }
  size_t n_faces() const override { return mesh_.source_faces; }
  size_t n_edges() const override { return 0; }

  // Checks after the reader returned; `reader_ok` is its result. Trailing
  // data can only be judged when the reader reads to the end of the data
  // (PLY readers stop after the face element).
  absl::Status Finish(bool reader_ok, bool check_trailing) {
    if (announced_vertices_ && mesh_.vertices.size() < *announced_vertices_) {
      return Error(absl::StrCat(format_, " header announces ",
                                *announced_vertices_, " vertices, file has ",
                                mesh_.vertices.size(), ShortfallHint()));
    }
    if (announced_faces_ && mesh_.source_faces < *announced_faces_) {
      return Error(absl::StrCat(format_, " header announces ",
                                *announced_faces_, " faces, file has ",
                                mesh_.source_faces, ShortfallHint()));
    }
    if (!reader_ok || in_.bad() || !announced_vertices_) {
      return Error(absl::StrCat("OpenMesh's ", format_,
                                " reader could not parse the data (malformed "
                                "or unsupported header?)"));
    }
    // A reader stops after the announced elements; anything but blanks
    // after them means the header's counts are wrong.
    size_t pos = buf_.Position();
    if (check_trailing && pos >= head_size()) {
      pos = pos - head_size() + body_start_;
      while (pos < bytes_.size() && IsBlank(bytes_[pos])) ++pos;
      if (pos < bytes_.size()) {
        return Error(absl::StrCat(
            format_, " file has data after the ", *announced_vertices_,
            " vertices and ", *announced_faces_,
            " faces its header announces (wrong count?): \"",
            TokenAt(bytes_, pos), "\" on line ", LineOf(bytes_, pos)));
      }
    }
    if (triangle_count_ > limits_.max_faces) {
      return Error(absl::StrCat(triangle_count_,
                                " triangles, over the limit of ",
                                limits_.max_faces));
    }
    return absl::OkStatus();
  }

  // The stream failed (and threw) inside the reader: it read past the end, or
  // met something that is not a number. Says which element and where.
  absl::Status StreamFailure() {
    const bool in_vertices =
        !announced_vertices_ || points_ < *announced_vertices_;
    const absl::string_view what = in_vertices ? "vertex" : "face";
    const uint64_t index = in_vertices ? points_ : mesh_.source_faces;
    const std::optional<uint64_t> announced =
        in_vertices ? announced_vertices_ : announced_faces_;
    if (in_.eof()) {
      if (announced) {
        return Error(absl::StrCat(format_, " header announces ", *announced,
                                  in_vertices ? " vertices" : " faces",
                                  ", file ends after ", index,
                                  " (truncated?)"));
      }
      return Error(absl::StrCat(format_, " file ends inside its header"));
    }
    size_t pos = buf_.Position();
    pos = pos >= head_size() ? pos - head_size() + body_start_ : body_start_;
    if (!announced_vertices_) {
      return Error(absl::StrCat(
          "OpenMesh's ", format_, " reader cannot parse its header near \"",
          TokenAt(bytes_, pos), "\" on line ", LineOf(bytes_, pos)));
    }
    return Error(absl::StrCat(
        format_, " ", what, " ", index, ": expected a number, found \"",
        TokenAt(bytes_, pos), "\" on line ", LineOf(bytes_, pos),
        " (NaN, Inf and text are not numbers here)"));
  }

  absl::Status status() const { return status_; }
  Mesh TakeMesh() { return std::move(mesh_); }

  // --- Everything else is data radish does not use. ---
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override {
    return HalfedgeHandle();
  }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void add_face_texcoords(FaceHandle, VertexHandle,
                          const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle,
                          const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(VertexHandle,
                  const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(HalfedgeHandle,
                  const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle,
                  const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(FaceHandle,
                  const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  // Fewer elements than announced: the reader hit the end, or stopped early.
  const char* ShortfallHint() const {
    return in_.eof() ? " (truncated?)" : " (wrong count?)";
  }

  size_t head_size() const {
    return buf_.size() - (bytes_.size() - body_start_);
  }

  VertexHandle AddVertex(double x, double y, double z) {
    if (mesh_.vertices.size() >=
        static_cast<size_t>(std::numeric_limits<int>::max())) {
      Fail(absl::StrCat(format_,
                        " file has more vertices than OpenMesh can "
                        "index"));
    }
    mesh_.vertices.push_back({x, y, z});
    return VertexHandle(static_cast<int>(mesh_.vertices.size() - 1));
  }

  absl::Status Error(std::string message) {
    status_ = absl::InvalidArgumentError(std::move(message));
    return status_;
  }

  [[noreturn]] void Fail(std::string message) {
    status_ = absl::InvalidArgumentError(std::move(message));
    throw AbortRead{};
  }

  const std::istream& in_;
  const TwoPartStreambuf& buf_;
  std::string_view bytes_;
  size_t body_start_;
  absl::string_view format_;
  MeshLimits limits_;

  Mesh mesh_;
  uint64_t points_ = 0;  // vertices whose coordinates were delivered
  uint64_t triangle_count_ = 0;
  std::optional<uint64_t> announced_vertices_;
  std::optional<uint64_t> announced_faces_;
  absl::Status status_;
};

std::mutex& OpenMeshMutex() {
  static std::mutex* mutex = new std::mutex;  // never destroyed: used at exit
  return *mutex;
}

}  // namespace

absl::StatusOr<Mesh> ReadMeshWithOpenMesh(std::string_view bytes,
                                          MeshFormat format,
                                          const MeshLimits& limits) {
  std::string head;
  size_t body_start = 0;
  bool check_trailing = true;
  absl::string_view name;
  std::string extension;
  if (format == MeshFormat::kPly) {
    absl::StatusOr<bool> face_is_last = CheckPlyHeader(bytes);
    if (!face_is_last.ok()) return face_is_last.status();
    check_trailing = *face_is_last;
    name = "PLY";
    extension = ".ply";
  } else {
    return absl::InternalError(absl::StrCat(
        "ReadMeshWithOpenMesh reads PLY (OFF is off_reader.h), not ",
        AsAbsl(MeshFormatName(format))));
  }

  TwoPartStreambuf buf(head, bytes.substr(body_start));
  std::istream in(&buf);
  // The readers ignore the stream state and keep looping over announced
  // counts (and per-face sizes) with stale values; an exception at the first
  // failed extraction stops them there.
  in.exceptions(std::ios_base::failbit | std::ios_base::badbit);
  FaceListImporter importer(in, buf, bytes, body_start, name, limits);
  OpenMesh::IO::Options options;  // no normals, colours or custom properties
  bool ok = false;
  {
    std::lock_guard<std::mutex> lock(OpenMeshMutex());
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
    try {
      ok = OpenMesh::IO::IOManager().read(in, extension, importer, options);
    } catch (const AbortRead&) {
      return importer.status();
    } catch (const std::exception& e) {
      // std::ios_base::failure from the stream (caught as std::exception:
      // libstdc++ throws it in two ABIs), or OpenMesh's own.
      if (in.rdstate() & (std::ios_base::failbit | std::ios_base::badbit)) {
        return importer.StreamFailure();
      }
      return absl::InvalidArgumentError(
          absl::StrCat("OpenMesh's ", name, " reader failed: ", e.what()));
    } catch (...) {
      return absl::InvalidArgumentError(
          absl::StrCat("OpenMesh's ", name, " reader failed"));
    }
  }
  if (absl::Status s = importer.Finish(ok, check_trailing); !s.ok()) return s;
  return importer.TakeMesh();
}

}  // namespace radish
