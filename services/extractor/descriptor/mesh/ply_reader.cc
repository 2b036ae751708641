#include "services/extractor/descriptor/mesh/ply_reader.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/extractor/descriptor/mesh/ply_cursors.h"
#include "services/extractor/descriptor/mesh/ply_header.h"
#include "services/extractor/descriptor/mesh/text_scan.h"
#include "spdlog/spdlog.h"

namespace radish {
namespace {

using mesh_internal::AsciiCursor;
using mesh_internal::BinaryCursor;
using mesh_internal::Got;
using mesh_internal::ParsePlyHeader;
using mesh_internal::PlyElement;
using mesh_internal::PlyFormat;
using mesh_internal::PlyHeader;
using mesh_internal::PlyProperty;
using mesh_internal::PlyType;
using mesh_internal::PlyTypeSize;

// What an element gives the mesh.
enum class Role { kOther, kVertex, kFace, kStrips };

// What a property of an element gives it.
enum class Use : uint8_t { kSkip, kX, kY, kZ, kIndices };

struct Op {
  Use use = Use::kSkip;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct Plan {
  Role role = Role::kOther;
  std::vector<Op> ops;  // one per property, in order
  // Binary vertices of scalars only: the record's size and where x, y and z
  // are in it (0: some property is a list).
  size_t stride = 0;
  size_t offset[3] = {0, 0, 0};
  PlyType xyz_type[3] = {PlyType::kFloat32, PlyType::kFloat32,
                         PlyType::kFloat32};
};

// Marks a strip restart (-1) among corners; never a vertex index, since
// vertex counts stay below it.
constexpr uint32_t kRestart = std::numeric_limits<uint32_t>::max();

template <typename... Parts>
absl::Status Invalid(const Parts&... parts) {
  return absl::InvalidArgumentError(absl::StrCat(parts...));
}

std::string Plural(const PlyElement& e) {
  if (e.name == "vertex") return "vertices";
  if (e.name == "face") return "faces";
  return absl::StrCat("\"", e.name, "\" elements");
}

// "42 vertices and 80 faces", for messages about the header's counts.
std::string Announced(const std::vector<PlyElement>& elements) {
  std::vector<std::string> parts;
  for (const PlyElement& e : elements) {
    parts.push_back(absl::StrCat(e.count, " ", Plural(e)));
  }
  if (parts.size() <= 1) return absl::StrJoin(parts, "");
  const std::string last = std::move(parts.back());
  parts.pop_back();
  return absl::StrCat(absl::StrJoin(parts, ", "), " and ", last);
}

// Each element's role and each property's use; refuses a header that gives
// no vertices or faces the reader can use. Sets *vertex to the index of the
// vertex element.
absl::StatusOr<std::vector<Plan>> PlanElements(const PlyHeader& header,
                                               size_t* vertex) {
  std::vector<Plan> plans(header.elements.size());
  bool have_vertex = false;
  for (size_t e = 0; e < header.elements.size(); ++e) {
    const PlyElement& element = header.elements[e];
    Plan& plan = plans[e];
    if (element.name == "vertex") {
      if (have_vertex) {
        return Invalid("PLY header has two vertex elements (lines ",
                       header.elements[*vertex].line, " and ", element.line,
                       ")");
      }
      have_vertex = true;
      *vertex = e;
      plan.role = Role::kVertex;
    } else if (element.name == "face") {
      plan.role = Role::kFace;
    } else if (element.name == "tristrips") {
      plan.role = Role::kStrips;
    }
    bool seen[3] = {false, false, false};
    bool have_indices = false;
    bool scalars_only = true;
    for (const PlyProperty& p : element.properties) {
      if (p.is_list) scalars_only = false;
      if (scalars_only && plan.role == Role::kVertex && p.name.size() == 1 &&
          p.name[0] >= 'x' && p.name[0] <= 'z' && !seen[p.name[0] - 'x']) {
        plan.offset[p.name[0] - 'x'] = plan.stride;
        plan.xyz_type[p.name[0] - 'x'] = p.type;
      }
      plan.stride += PlyTypeSize(p.type);
      Op op{Use::kSkip, p.type, p.is_list, p.count_type};
      if (plan.role == Role::kVertex && p.name.size() == 1 &&
          p.name[0] >= 'x' && p.name[0] <= 'z') {
        const int axis = p.name[0] - 'x';
        if (p.is_list) {
          return Invalid("PLY vertex property \"", p.name,
                         "\" (element on line ", element.line,
                         ") is a list; x, y and z are scalars");
        }
        if (!seen[axis])
          op.use = static_cast<Use>(static_cast<int>(Use::kX) + axis);
        seen[axis] = true;
      } else if ((plan.role == Role::kFace || plan.role == Role::kStrips) &&
                 !have_indices &&
                 (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (!p.is_list) {
          return Invalid("PLY ", element.name, " property \"", p.name,
                         "\" (element on line ", element.line,
                         ") is a scalar; it must be a list");
        }
        op.use = Use::kIndices;
        have_indices = true;
      }
      plan.ops.push_back(op);
    }
    if (!scalars_only) plan.stride = 0;
    if (plan.role == Role::kVertex && !(seen[0] && seen[1] && seen[2])) {
      const char* missing = !seen[0] ? "x" : !seen[1] ? "y" : "z";
      return Invalid(
          "PLY header has no vertex element with x, y and z properties "
          "(element \"vertex\" on line ",
          element.line, " has no \"", missing, "\")");
    }
    if ((plan.role == Role::kFace || plan.role == Role::kStrips) &&
        !have_indices && element.count > 0) {
      return Invalid("PLY element \"", element.name, "\" (line ", element.line,
                     ") has no vertex_indices list");
    }
  }
  if (!have_vertex) {
    return Invalid(
        "PLY header has no vertex element with x, y and z properties");
  }
  return plans;
}

// The least bytes one record of `element` takes: a binary record its
// scalars and list counts, an ASCII one two per value (a digit, a blank).
uint64_t LeastRecordBytes(const PlyElement& element, PlyFormat format) {
  uint64_t bytes = 0;
  for (const PlyProperty& p : element.properties) {
    bytes += format == PlyFormat::kAscii
                 ? 2
                 : PlyTypeSize(p.is_list ? p.count_type : p.type);
  }
  return bytes;
}

// Refuses counts the limits or the bytes after the header cannot hold,
// before anything is allocated.
absl::Status CheckCounts(const PlyHeader& header,
                         const std::vector<Plan>& plans, uint64_t remaining,
                         const MeshLimits& limits, uint64_t vertices) {
  for (size_t e = 0; e < plans.size(); ++e) {
    const PlyElement& element = header.elements[e];
    if (plans[e].role == Role::kFace && element.count > limits.max_faces) {
      return Invalid("PLY header announces ", element.count, " ",
                     Plural(element), ", over the limit of ", limits.max_faces,
                     " triangles");
    }
  }
  // The last ASCII value needs no blank after it.
  const uint64_t budget =
      remaining + (header.format == PlyFormat::kAscii ? 1 : 0);
  uint64_t need = 0;
  for (const PlyElement& element : header.elements) {
    const uint64_t least = LeastRecordBytes(element, header.format);
    if (least == 0) continue;
    if (element.count > (budget - need) / least) {
      return Invalid("PLY header announces ", Announced(header.elements),
                     ", more than the remaining ", remaining,
                     " bytes can hold (truncated?)");
    }
    need += element.count * least;
  }
  if (vertices >= kRestart) {
    return Invalid("PLY header announces ", vertices,
                   " vertices, more than radish can index");
  }
  return absl::OkStatus();
}

// What reading the body builds. The check of data after the last element
// reads into a scratch one that stores nothing.
struct Output {
  Mesh mesh;
  uint64_t triangles = 0;  // counted past the limit too
  bool store = true;
};

// Reads the records of the elements of a body through `Cursor`.
template <class Cursor>
class BodyReader {
 public:
  BodyReader(const PlyHeader& header, const std::vector<Plan>& plans,
             const MeshLimits& limits, uint64_t vertices)
      : header_(header), plans_(plans), limits_(limits), vertices_(vertices) {}

  // Reads `count` records of element `e` at `c` into `out`.
  absl::Status ReadElement(size_t e, uint64_t count, Cursor& c, Output& out) {
    const PlyElement& element = header_.elements[e];
    const Plan& plan = plans_[e];
    if (plan.ops.empty()) return absl::OkStatus();
    uint64_t first = 0;
    if constexpr (!Cursor::kText) {
      if (plan.role == Role::kVertex && out.store) {
        first = FastVertices(plan, count, c, out);
      } else if (plan.role == Role::kFace) {
        first = FastFaces(plan, count, c, out);
      }
    }
    for (uint64_t i = first; i < count; ++i) {
      double xyz[3] = {0, 0, 0};
      corners_.clear();
      for (const Op& op : plan.ops) {
        Got got;
        if (!op.is_list) {
          if (op.use == Use::kSkip) {
            got = c.Skip(op.type);
          } else {
            double& value =
                xyz[static_cast<int>(op.use) - static_cast<int>(Use::kX)];
            got = c.Number(op.type, &value);
            if (Cursor::kText && got == Got::kOk && !std::isfinite(value)) {
              got = Got::kBad;
            }
            if (got == Got::kBad) {
              return Invalid("PLY ", element.name, " ", i,
                             ": expected a number, found \"", c.Shown(), "\" ",
                             c.Where(),
                             " (NaN, Inf and text are not numbers here)");
            }
          }
        } else {
          got = ReadList(element, i, op, plan.role, c);
          if (!status_.ok()) return std::exchange(status_, absl::OkStatus());
        }
        if (got == Got::kEnd) {
          return Invalid("PLY header announces ", element.count, " ",
                         Plural(element), ", file ends after ", i,
                         " (truncated?)");
        }
        if (got == Got::kBad) {
          return Invalid("PLY ", element.name, " ", i,
                         ": expected an integer, found \"", c.Shown(), "\" ",
                         c.Where());
        }
      }
      if (plan.role == Role::kVertex) {
        if (out.store) out.mesh.vertices.push_back({xyz[0], xyz[1], xyz[2]});
      } else if (plan.role == Role::kFace) {
        if (corners_.size() < 3) {
          return Invalid("PLY ", element.name, " ", i, " has ", corners_.size(),
                         " vertices; a face needs at least 3 (", c.Where(),
                         ")");
        }
        AddPolygon(out);
      } else if (plan.role == Role::kStrips) {
        AddStrips(out);
      }
    }
    return absl::OkStatus();
  }

 private:
  // A list: its count, then its items (vertex indices kept in corners_, the
  // rest skipped). Sets status_ for errors of its own.
  Got ReadList(const PlyElement& element, uint64_t i, const Op& op, Role role,
               Cursor& c) {
    int64_t n;
    Got got = c.Integer(op.count_type, &n);
    if (got != Got::kOk) return got;
    if (n < 0) {
      status_ = Invalid("PLY ", element.name, " ", i, ": list has a count of ",
                        n, " ", c.Where());
      return Got::kBad;
    }
    if (static_cast<uint64_t>(n) > c.RoomFor(op.type)) {
      status_ = Invalid(
          "PLY header announces ", element.count, " ", Plural(element),
          ", file ends after ", i, " (truncated?): ", element.name, " ", i,
          " has a list of ", n, " values ", c.Where(),
          ", more than the remaining ", c.remaining(), " bytes can hold");
      return Got::kBad;
    }
    if (op.use != Use::kIndices) {
      for (int64_t j = 0; j < n; ++j) {
        if ((got = c.Skip(op.type)) != Got::kOk) return got;
      }
      return Got::kOk;
    }
    for (int64_t j = 0; j < n; ++j) {
      int64_t index;
      if ((got = c.Integer(op.type, &index)) != Got::kOk) return got;
      if (index == -1 && role == Role::kStrips) {
        corners_.push_back(kRestart);
        continue;
      }
      if (index < 0 || static_cast<uint64_t>(index) >= vertices_) {
        status_ = Invalid("PLY ", element.name, " ", i, " refers to vertex ",
                          index, " of ", vertices_, " (", c.Where(), ")");
        return Got::kBad;
      }
      corners_.push_back(static_cast<uint32_t>(index));
    }
    return Got::kOk;
  }

  // Binary vertices of scalars only, as many as the bytes hold, straight
  // from fixed offsets; returns how many. The general loop reads on.
  uint64_t FastVertices(const Plan& plan, uint64_t count, Cursor& c,
                        Output& out) {
    if (plan.stride == 0) return 0;
    const uint64_t n = std::min<uint64_t>(count, c.remaining() / plan.stride);
    const char* p = c.data();
    std::vector<Vec3>& v = out.mesh.vertices;
    const auto& [ox, oy, oz] = plan.offset;
    const auto& t = plan.xyz_type;
    if (t[0] == PlyType::kFloat32 && t[1] == t[0] && t[2] == t[0]) {
      for (uint64_t i = 0; i < n; ++i, p += plan.stride) {
        v.push_back({Cursor::template Raw<float>(p + ox),
                     Cursor::template Raw<float>(p + oy),
                     Cursor::template Raw<float>(p + oz)});
      }
    } else if (t[0] == PlyType::kFloat64 && t[1] == t[0] && t[2] == t[0]) {
      for (uint64_t i = 0; i < n; ++i, p += plan.stride) {
        v.push_back({Cursor::template Raw<double>(p + ox),
                     Cursor::template Raw<double>(p + oy),
                     Cursor::template Raw<double>(p + oz)});
      }
    } else {
      for (uint64_t i = 0; i < n; ++i, p += plan.stride) {
        v.push_back({Cursor::Load(t[0], p + ox), Cursor::Load(t[1], p + oy),
                     Cursor::Load(t[2], p + oz)});
      }
    }
    c.Advance(n * plan.stride);
    return n;
  }

  // Binary faces whose only property is a list of a one-byte count and
  // 4-byte integer indices (what most writers emit). Stops, for the general
  // loop to read on and report, at anything else: fewer than 3 corners, an
  // index out of range, the end of the data. Returns the faces read.
  uint64_t FastFaces(const Plan& plan, uint64_t count, Cursor& c, Output& out) {
    if (plan.ops.size() != 1) return 0;
    const Op& op = plan.ops[0];
    if (PlyTypeSize(op.count_type) != 1 ||
        (op.type != PlyType::kInt32 && op.type != PlyType::kUint32)) {
      return 0;
    }
    const bool signed_count = op.count_type == PlyType::kInt8;
    const bool signed_index = op.type == PlyType::kInt32;
    const char* p = c.data();
    const char* const end = p + c.remaining();
    uint64_t i = 0;
    for (; i < count && p < end; ++i) {
      const int k =
          signed_count ? static_cast<int8_t>(*p) : static_cast<uint8_t>(*p);
      if (k < 3 || end - p < 1 + 4 * k) break;
      corners_.clear();
      for (int j = 0; j < k; ++j) {
        const uint32_t raw = Cursor::template Raw<uint32_t>(p + 1 + 4 * j);
        const int64_t index = signed_index ? static_cast<int32_t>(raw) : raw;
        if (index < 0 || static_cast<uint64_t>(index) >= vertices_) break;
        corners_.push_back(static_cast<uint32_t>(index));
      }
      if (corners_.size() != static_cast<size_t>(k)) break;
      p += 1 + 4 * k;
      AddPolygon(out);
    }
    c.Advance(p - c.data());
    return i;
  }

  void Add(Output& out, uint32_t a, uint32_t b, uint32_t c) {
    ++out.triangles;
    if (out.store && out.triangles <= limits_.max_faces) {
      out.mesh.triangles.push_back({a, b, c});
    }
  }

  // Fan triangulation: a k-gon gives k - 2 triangles.
  void AddPolygon(Output& out) {
    for (size_t k = 1; k + 1 < corners_.size(); ++k) {
      Add(out, corners_[0], corners_[k], corners_[k + 1]);
    }
    ++out.mesh.source_faces;
  }

  // Strips separated by restarts; every other triangle is turned so all
  // keep the strip's winding, and degenerate ones are dropped.
  void AddStrips(Output& out) {
    size_t begin = 0;
    while (begin < corners_.size()) {
      size_t end = begin;
      while (end < corners_.size() && corners_[end] != kRestart) ++end;
      for (size_t k = begin; k + 2 < end; ++k) {
        uint32_t a = corners_[k], b = corners_[k + 1];
        const uint32_t c = corners_[k + 2];
        if ((k - begin) % 2 == 1) std::swap(a, b);
        if (a == b || b == c || a == c) continue;
        Add(out, a, b, c);
        ++out.mesh.source_faces;
      }
      begin = end + 1;
    }
  }

  const PlyHeader& header_;
  const std::vector<Plan>& plans_;
  MeshLimits limits_;
  uint64_t vertices_;
  std::vector<uint32_t> corners_;
  absl::Status status_;
};

template <class Cursor>
absl::StatusOr<Mesh> ReadBody(std::string_view bytes, const PlyHeader& header,
                              const std::vector<Plan>& plans,
                              const MeshLimits& limits, uint64_t vertices,
                              std::string_view subject) {
  BodyReader<Cursor> reader(header, plans, limits, vertices);
  Cursor c(bytes, header.body_start);
  Output out;
  out.mesh.vertices.reserve(vertices);
  uint64_t faces = 0;
  for (size_t e = 0; e < plans.size(); ++e) {
    if (plans[e].role == Role::kFace) faces += header.elements[e].count;
  }
  out.mesh.triangles.reserve(std::min<uint64_t>(faces, limits.max_faces));
  for (size_t e = 0; e < plans.size(); ++e) {
    if (absl::Status s =
            reader.ReadElement(e, header.elements[e].count, c, out);
        !s.ok()) {
      return s;
    }
  }

  if (!c.AtEnd()) {
    const size_t pos = c.pos();
    const std::string where = Cursor::kText
                                  ? absl::StrCat("line ", LineOf(bytes, pos))
                                  : absl::StrCat("byte ", pos);
    // One more record of the last element with properties means a count
    // that is too small; anything else is ignored, as OFF's filter scripts.
    size_t last = plans.size();
    while (last > 0 && plans[last - 1].ops.empty()) --last;
    Cursor probe = c;
    Output scratch;
    scratch.store = false;
    if (last > 0 && reader.ReadElement(last - 1, 1, probe, scratch).ok()) {
      const PlyElement& element = header.elements[last - 1];
      return Invalid("PLY file has data after the ", Announced(header.elements),
                     " its header announces: from ", where,
                     " on it reads as one more ", element.name,
                     ", so the header's count of ", Plural(element),
                     " is wrong (", TokenAt(bytes, pos), ")");
    }
    spdlog::warn(
        "{}: PLY data after the {} its header announces is ignored, from {} "
        "on ({} bytes)",
        std::string(subject), Announced(header.elements), where,
        bytes.size() - pos);
  }

  std::vector<std::string> skipped;
  for (size_t e = 0; e < plans.size(); ++e) {
    const PlyElement& element = header.elements[e];
    if (plans[e].role == Role::kOther && element.count > 0) {
      skipped.push_back(absl::StrCat(element.name, " (", element.count, ")"));
    }
  }
  if (!skipped.empty()) {
    spdlog::warn(
        "{}: PLY elements not read (radish reads vertex x, y, z, face and "
        "tristrips vertex_indices): {}",
        std::string(subject), absl::StrJoin(skipped, ", "));
  }
  if (out.triangles > limits.max_faces) {
    return Invalid(out.triangles, " triangles, over the limit of ",
                   limits.max_faces);
  }
  return std::move(out.mesh);
}

}  // namespace

absl::StatusOr<Mesh> ReadPly(std::string_view bytes, const MeshLimits& limits,
                             std::string_view subject) {
  absl::StatusOr<PlyHeader> header = ParsePlyHeader(bytes);
  if (!header.ok()) return header.status();
  size_t vertex = 0;
  absl::StatusOr<std::vector<Plan>> plans = PlanElements(*header, &vertex);
  if (!plans.ok()) return plans.status();
  const uint64_t vertices = header->elements[vertex].count;
  if (absl::Status s = CheckCounts(
          *header, *plans, bytes.size() - header->body_start, limits, vertices);
      !s.ok()) {
    return s;
  }
  constexpr bool kLittle = std::endian::native == std::endian::little;
  switch (header->format) {
    case PlyFormat::kAscii:
      return ReadBody<AsciiCursor>(bytes, *header, *plans, limits, vertices,
                                   subject);
    case PlyFormat::kBinaryLittleEndian:
      return ReadBody<BinaryCursor<!kLittle>>(bytes, *header, *plans, limits,
                                              vertices, subject);
    case PlyFormat::kBinaryBigEndian:
      return ReadBody<BinaryCursor<kLittle>>(bytes, *header, *plans, limits,
                                             vertices, subject);
  }
  return absl::InternalError("PLY: unknown format");
}

}  // namespace radish
