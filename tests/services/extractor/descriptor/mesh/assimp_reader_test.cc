// The formats read through assimp, from files the test writes: COLLADA with
// two instances of one mesh under different node transforms (and a lines
// primitive to ignore), a 3MF package (a zip the test assembles) whose build
// item moves its object, the frames assimp converts into (COLLADA Z_UP turned
// to Y up, 3MF as written), and what assimp cannot read.
#include "services/extractor/descriptor/mesh/assimp_reader.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/assimp_format_writers.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

// A unit quad (two triangles once assimp triangulates it), instanced at the
// origin and at x + 10 scaled by 2; a line primitive beside it.
std::string TwoInstancesDae() {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="quad" name="quad">
      <mesh>
        <source id="quad-pos">
          <float_array id="quad-pos-array" count="12">0 0 0 1 0 0 1 1 0 0 1 0</float_array>
          <technique_common>
            <accessor source="#quad-pos-array" count="4" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="quad-vtx"><input semantic="POSITION" source="#quad-pos"/></vertices>
        <polylist count="1">
          <input semantic="VERTEX" source="#quad-vtx" offset="0"/>
          <vcount>4</vcount>
          <p>0 1 2 3</p>
        </polylist>
        <lines count="1">
          <input semantic="VERTEX" source="#quad-vtx" offset="0"/>
          <p>0 2</p>
        </lines>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="a"><instance_geometry url="#quad"/></node>
      <node id="b">
        <matrix>2 0 0 10  0 2 0 0  0 0 2 0  0 0 0 1</matrix>
        <instance_geometry url="#quad"/>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
}

// A tetrahedron, moved by the build item's transform to x + 5.
std::string TetrahedronThreeMf() {
  const testing::PolygonMesh tetrahedron{
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
      {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
  return testing::Write3mf(tetrahedron, {.translation = {5, 0, 0}});
}

double MaxX(const Mesh& m) {
  double x = -1e300;
  for (const Vec3& v : m.vertices) x = std::max(x, v[0]);
  return x;
}
double MinX(const Mesh& m) {
  double x = 1e300;
  for (const Vec3& v : m.vertices) x = std::min(x, v[0]);
  return x;
}

TEST(AssimpReader, ColladaInstancesAreFlattenedWithTheirTransforms) {
  absl::StatusOr<Mesh> m = ReadWithAssimp(TwoInstancesDae(), "dae", {}, "t");
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 4u);  // a quad twice, the line ignored
  EXPECT_DOUBLE_EQ(MinX(*m), 0);
  EXPECT_DOUBLE_EQ(MaxX(*m), 12);  // 10 + 2 * 1
  // Through the format table, by extension.
  ReadOptions o;
  o.filename = "scene.DAE";
  absl::StatusOr<FormatDecision> d = DecideMeshFormat(TwoInstancesDae(), o);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->format, MeshFormat::kDae);
  absl::StatusOr<Mesh> via_table = ReadMesh(TwoInstancesDae(), o);
  ASSERT_TRUE(via_table.ok()) << via_table.status();
  EXPECT_EQ(via_table->triangles.size(), 4u);
}

double Min(const Mesh& m, int axis) {
  double low = 1e300;
  for (const Vec3& v : m.vertices) low = std::min(low, v[axis]);
  return low;
}
double Max(const Mesh& m, int axis) {
  double high = -1e300;
  for (const Vec3& v : m.vertices) high = std::max(high, v[axis]);
  return high;
}

TEST(AssimpReader, ColladaZUpIsTurnedIntoAssimpsYUp) {
  // The quads lie in z = 0 of the file; (x, y, z) -> (x, z, -y) puts them
  // in y = 0, the second instance (scale 2) down to z = -2.
  absl::StatusOr<Mesh> m = ReadWithAssimp(TwoInstancesDae(), "dae", {}, "t");
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(Min(*m, 1), 0);
  EXPECT_EQ(Max(*m, 1), 0);
  EXPECT_EQ(Min(*m, 2), -2);
  EXPECT_EQ(Max(*m, 2), 0);
  std::string y_up = TwoInstancesDae();
  y_up.replace(y_up.find("Z_UP"), 4, "Y_UP");
  m = ReadWithAssimp(y_up, "dae", {}, "t");
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(Min(*m, 2), 0);
  EXPECT_EQ(Max(*m, 2), 0);
  EXPECT_EQ(Max(*m, 1), 2);
}

TEST(AssimpReader, ThreeMfKeepsTheFilesFrame) {
  absl::StatusOr<Mesh> m = ReadWithAssimp(TetrahedronThreeMf(), "3mf", {}, "t");
  ASSERT_TRUE(m.ok()) << m.status();
  for (int axis : {1, 2}) {
    EXPECT_NEAR(Min(*m, axis), 0, 1e-9);
    EXPECT_NEAR(Max(*m, axis), 1, 1e-9);
  }
}

TEST(AssimpReader, ThreeMfBuildItemsMoveTheirObjects) {
  absl::StatusOr<Mesh> m = ReadWithAssimp(TetrahedronThreeMf(), "3mf", {}, "t");
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 4u);
  EXPECT_NEAR(MinX(*m), 5, 1e-9);
  EXPECT_NEAR(MaxX(*m), 6, 1e-9);
}

TEST(AssimpReader, WhatItCannotReadIsRefusedWithAReason) {
  absl::StatusOr<Mesh> m = ReadWithAssimp("not a scene at all", "dae", {}, "t");
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(), HasSubstr("assimp cannot read it"));
  MeshLimits tight;
  tight.max_faces = 3;
  m = ReadWithAssimp(TwoInstancesDae(), "dae", tight, "t");
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(), HasSubstr("limit"));
  std::string lines_only = TwoInstancesDae();
  const size_t a = lines_only.find("<polylist");
  const size_t b = lines_only.find("</polylist>") + 11;
  lines_only.erase(a, b - a);
  m = ReadWithAssimp(lines_only, "dae", {}, "t");
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(),
              ::testing::AnyOf(HasSubstr("no triangles"), HasSubstr("assimp")));
}

}  // namespace
}  // namespace radish
