#include "tests/testing/assimp_format_writers.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "tests/testing/append_bytes.h"

namespace radish::testing {
namespace {

// A 3DS chunk: id, length including this 6-byte header, then `body`.
std::string Chunk(uint16_t id, const std::string& body) {
  std::string out;
  Append<uint16_t>(out, id);
  Append<uint32_t>(out, static_cast<uint32_t>(6 + body.size()));
  return out + body;
}

// Corners of every face as triangles (fans).
std::vector<Triangle> Fans(const PolygonMesh& m) {
  std::vector<Triangle> out;
  for (const auto& f : m.faces) {
    for (size_t i = 1; i + 1 < f.size(); ++i)
      out.push_back({f[0], f[i], f[i + 1]});
  }
  return out;
}

}  // namespace

PolygonMesh PolygonsOf(const Mesh& mesh) {
  PolygonMesh out;
  out.vertices = mesh.vertices;
  out.faces.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles)
    out.faces.push_back({t[0], t[1], t[2]});
  return out;
}

std::string WriteFbxAscii(const PolygonMesh& m,
                          const std::vector<FbxModel>& chain) {
  std::string vertices, indices;
  for (const Vec3& v : m.vertices) {
    absl::StrAppendFormat(&vertices, "%s%.9g,%.9g,%.9g",
                          vertices.empty() ? "" : ",", v.x, v.y, v.z);
  }
  size_t index_count = 0;
  for (const auto& f : m.faces) {
    for (size_t i = 0; i < f.size(); ++i) {
      // The last corner of a polygon is written as -(index + 1).
      const int64_t value =
          i + 1 == f.size() ? -int64_t{f[i]} - 1 : int64_t{f[i]};
      absl::StrAppend(&indices, index_count++ == 0 ? "" : ",", value);
    }
  }
  // Models are objects 2000, 2001, ...; the geometry is 1000.
  std::string models, connections;
  for (size_t i = 0; i < chain.size(); ++i) {
    const Vec3& t = chain[i].transform.translation;
    const Vec3& r = chain[i].rotation_degrees;
    const Vec3& s = chain[i].transform.scale;
    absl::StrAppendFormat(&models, R"(	Model: %d, "Model::node%d", "Mesh" {
		Version: 232
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",%.9g,%.9g,%.9g
			P: "Lcl Rotation", "Lcl Rotation", "", "A",%.9g,%.9g,%.9g
			P: "Lcl Scaling", "Lcl Scaling", "", "A",%.9g,%.9g,%.9g
		}
		Shading: T
		Culling: "CullingOff"
	}
)",
                          2000 + i, i, t.x, t.y, t.z, r.x, r.y, r.z, s.x, s.y,
                          s.z);
    absl::StrAppendFormat(&connections, "\tC: \"OO\",%d,%d\n", 2000 + i,
                          i == 0 ? 0 : 2000 + i - 1);
  }
  if (!chain.empty()) {
    absl::StrAppendFormat(&connections, "\tC: \"OO\",1000,%d\n",
                          2000 + chain.size() - 1);
  }
  return absl::StrFormat(
      R"(; FBX 7.4.0 project file
; written by radish tests
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
	Creator: "radish tests"
}
GlobalSettings:  {
	Version: 1000
	Properties70:  {
		P: "UnitScaleFactor", "double", "Number", "",1
	}
}
Definitions:  {
	Version: 100
	Count: %d
	ObjectType: "Model" {
		Count: %d
	}
	ObjectType: "Geometry" {
		Count: 1
	}
}
Objects:  {
	Geometry: 1000, "Geometry::mesh", "Mesh" {
		Vertices: *%d {
			a: %s
		}
		PolygonVertexIndex: *%d {
			a: %s
		}
		GeometryVersion: 124
	}
%s}
Connections:  {
%s}
)",
      chain.size() + 1, chain.size(), 3 * m.vertices.size(), vertices,
      index_count, indices, models, connections);
}

std::string WriteFbxAscii(const PolygonMesh& m, const ScaleTranslate& node) {
  return WriteFbxAscii(m, std::vector<FbxModel>{{node, {0, 0, 0}}});
}

std::string Write3ds(const PolygonMesh& m, const ScaleTranslate* mesh_matrix) {
  std::string matrix;
  if (mesh_matrix != nullptr) {
    // Rows of the 3x3 part, then the translation.
    const Vec3& s = mesh_matrix->scale;
    const Vec3& t = mesh_matrix->translation;
    for (double value :
         {s.x, 0.0, 0.0, 0.0, s.y, 0.0, 0.0, 0.0, s.z, t.x, t.y, t.z}) {
      Append<float>(matrix, static_cast<float>(value));
    }
    matrix = Chunk(0x4160, matrix);
  }
  const std::vector<Triangle> triangles = Fans(m);
  std::string objects;
  size_t next = 0;
  int object = 0;
  while (next < triangles.size()) {
    // One object: faces until its uint16 vertex or face count would overflow.
    std::unordered_map<uint32_t, uint16_t> local;
    std::vector<Vec3> vertices;
    std::string faces;
    uint16_t face_count = 0;
    for (; next < triangles.size() && face_count < 0xffff; ++next) {
      const Triangle& t = triangles[next];
      size_t fresh = 0;
      for (uint32_t v : t) fresh += local.count(v) == 0 ? 1 : 0;
      if (vertices.size() + fresh > 0xffff) break;
      for (uint32_t v : t) {
        auto [it, added] = local.emplace(v, vertices.size());
        if (added) vertices.push_back(m.vertices[v]);
        Append<uint16_t>(faces, it->second);
      }
      Append<uint16_t>(faces, 0);  // edge and wrap flags
      ++face_count;
    }
    std::string points;
    Append<uint16_t>(points, static_cast<uint16_t>(vertices.size()));
    for (const Vec3& v : vertices) {
      Append<float>(points, static_cast<float>(v.x));
      Append<float>(points, static_cast<float>(v.y));
      Append<float>(points, static_cast<float>(v.z));
    }
    std::string face_list;
    Append<uint16_t>(face_list, face_count);
    face_list += faces;
    const std::string trimesh = Chunk(
        0x4100, Chunk(0x4110, points) + matrix + Chunk(0x4120, face_list));
    const std::string name = absl::StrCat("obj", object++);
    objects +=
        Chunk(0x4000, std::string(name.c_str(), name.size() + 1) + trimesh);
  }
  std::string version;
  Append<uint32_t>(version, 3);
  return Chunk(0x4D4D, Chunk(0x0002, version) + Chunk(0x3D3D, objects));
}

std::string WriteDirectX(const PolygonMesh& m, const ScaleTranslate& frame) {
  std::vector<std::string> vertices, faces;
  for (const Vec3& v : m.vertices) {
    vertices.push_back(absl::StrFormat("%.9g;%.9g;%.9g;", v.x, v.y, v.z));
  }
  for (const auto& f : m.faces) {
    faces.push_back(absl::StrCat(f.size(), ";", absl::StrJoin(f, ","), ";"));
  }
  // ", " and not ",": assimp's parser reads "2,0" as 2.0 (a decimal comma).
  const Vec3& s = frame.scale;
  const Vec3& t = frame.translation;
  return absl::StrFormat(
      R"(xof 0303txt 0032
// written by radish tests
Frame node {
  FrameTransformMatrix {
    %.9g, 0, 0, 0,
    0, %.9g, 0, 0,
    0, 0, %.9g, 0,
    %.9g, %.9g, %.9g, 1;;
  }
  Mesh mesh {
    %d;
    %s;
    %d;
    %s;
  }
}
)",
      s.x, s.y, s.z, t.x, t.y, t.z, vertices.size(),
      absl::StrJoin(vertices, ",\n    "), faces.size(),
      absl::StrJoin(faces, ",\n    "));
}

std::string WriteDxf(const PolygonMesh& m,
                     const std::vector<std::array<Vec3, 2>>& lines) {
  std::string out = "0\nSECTION\n2\nENTITIES\n";
  // Group codes 10/20/30 + corner: the corner's x, y, z.
  const auto corner = [&out](int i, const Vec3& v) {
    absl::StrAppendFormat(&out, "%d\n%.9g\n%d\n%.9g\n%d\n%.9g\n", 10 + i, v.x,
                          20 + i, v.y, 30 + i, v.z);
  };
  for (const auto& f : m.faces) {
    std::vector<std::vector<uint32_t>> pieces;
    if (f.size() <= 4) {
      pieces.push_back(f);
    } else {
      for (size_t i = 1; i + 1 < f.size(); ++i) {
        pieces.push_back({f[0], f[i], f[i + 1]});
      }
    }
    for (const auto& p : pieces) {
      out += "0\n3DFACE\n8\n0\n";
      for (int i = 0; i < 4; ++i) {
        corner(i, m.vertices[p[std::min<size_t>(i, p.size() - 1)]]);
      }
    }
  }
  for (const auto& [a, b] : lines) {
    out += "0\nLINE\n8\n0\n";
    corner(0, a);
    corner(1, b);
  }
  return out + "0\nENDSEC\n0\nEOF\n";
}

namespace {

// Raw deflate (no zlib header), as zip's method 8 stores it.
std::string Deflate(const std::string& data) {
  z_stream z{};
  deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, -MAX_WBITS, 8,
               Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&z, data.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

std::string Zip(const std::vector<std::pair<std::string, std::string>>& files,
                bool deflate) {
  std::string out, central;
  for (const auto& [name, data] : files) {
    const auto crc = static_cast<uint32_t>(
        crc32(0, reinterpret_cast<const Bytef*>(data.data()), data.size()));
    const std::string packed = deflate ? Deflate(data) : data;
    const uint16_t method = deflate ? 8 : 0;
    const auto offset = static_cast<uint32_t>(out.size());
    const auto size = static_cast<uint32_t>(data.size());
    const auto packed_size = static_cast<uint32_t>(packed.size());
    const auto name_size = static_cast<uint16_t>(name.size());
    // Local header: signature, version 2.0, no flags, the method, no time.
    Append<uint32_t>(out, 0x04034b50);
    for (uint16_t v :
         {uint16_t{20}, uint16_t{0}, method, uint16_t{0}, uint16_t{0}}) {
      Append<uint16_t>(out, v);
    }
    for (uint32_t v : {crc, packed_size, size}) Append<uint32_t>(out, v);
    Append<uint16_t>(out, name_size);
    Append<uint16_t>(out, 0);
    out += name + packed;
    // Its central directory entry.
    Append<uint32_t>(central, 0x02014b50);
    for (uint16_t v : {uint16_t{20}, uint16_t{20}, uint16_t{0}, method,
                       uint16_t{0}, uint16_t{0}}) {
      Append<uint16_t>(central, v);
    }
    for (uint32_t v : {crc, packed_size, size}) Append<uint32_t>(central, v);
    for (uint16_t v :
         {name_size, uint16_t{0}, uint16_t{0}, uint16_t{0}, uint16_t{0}}) {
      Append<uint16_t>(central, v);
    }
    Append<uint32_t>(central, 0);  // external attributes
    Append<uint32_t>(central, offset);
    central += name;
  }
  const auto central_offset = static_cast<uint32_t>(out.size());
  const auto count = static_cast<uint16_t>(files.size());
  out += central;
  Append<uint32_t>(out, 0x06054b50);
  for (uint16_t v : {uint16_t{0}, uint16_t{0}, count, count}) {
    Append<uint16_t>(out, v);
  }
  Append<uint32_t>(out, static_cast<uint32_t>(central.size()));
  Append<uint32_t>(out, central_offset);
  Append<uint16_t>(out, 0);
  return out;
}

}  // namespace

std::string StoredZip(
    const std::vector<std::pair<std::string, std::string>>& files) {
  return Zip(files, false);
}

std::string DeflatedZip(
    const std::vector<std::pair<std::string, std::string>>& files) {
  return Zip(files, true);
}

std::string Write3mf(const PolygonMesh& m, const ScaleTranslate& item,
                     bool deflate) {
  std::string model =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<model unit=\"millimeter\" xml:lang=\"en-US\" "
      "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n"
      "<resources><object id=\"1\" type=\"model\"><mesh><vertices>\n";
  for (const Vec3& v : m.vertices) {
    absl::StrAppendFormat(
        &model, "<vertex x=\"%.9g\" y=\"%.9g\" z=\"%.9g\"/>\n", v.x, v.y, v.z);
  }
  model += "</vertices><triangles>\n";
  for (const Triangle& t : Fans(m)) {
    absl::StrAppendFormat(&model, "<triangle v1=\"%d\" v2=\"%d\" v3=\"%d\"/>\n",
                          t[0], t[1], t[2]);
  }
  const Vec3& s = item.scale;
  const Vec3& t = item.translation;
  absl::StrAppendFormat(&model,
                        "</triangles></mesh></object></resources>\n"
                        "<build><item objectid=\"1\" transform=\"%.9g 0 0 0 "
                        "%.9g 0 0 0 %.9g %.9g %.9g %.9g\"/></build>\n"
                        "</model>\n",
                        s.x, s.y, s.z, t.x, t.y, t.z);
  return Zip(
      {
          {"[Content_Types].xml",
           R"(<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types"><Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/><Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>)"},
          {"_rels/.rels",
           R"(<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>)"},
          {"3D/3dmodel.model", model},
      },
      deflate);
}

}  // namespace radish::testing
