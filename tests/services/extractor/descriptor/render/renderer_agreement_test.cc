// The CPU rasteriser stands in for the EGL renderer (spec §1.6) because the
// two give the same images within the tolerances below, on Mesa's llvmpipe.
//
// Measured here (Mesa 22.3.6 llvmpipe, Debian 12) on the meshes below, 13
// views at W = 256, 128 and 126 (126: the CPU's scalar path):
//  - coverage: identical on every pixel (same 1/256-pixel snapping and the
//    same top-left rule; GL does not fix either, so another driver may differ
//    on centres within 1/256 pixel of an edge);
//  - gray on pixels both cover: max |diff| <= 5e-5 but for 2 pixels in all
//    (3.2e-4, and 2.0e-3 on a rotated blob); > 1e-5 on at most 5 pixels of
//    851,968 per mesh. What differs is float rounding of the interpolation
//    and, at the 2.0e-3 pixel, which of two surfaces at equal float depth
//    wins.
// On the 300 meshes of shapes-dev at W = 256 (measured once, not a test
// here): coverage differs on 6 of 255.6M pixels, |diff| > 1e-3 on 0.025%
// (z-fighting between coincident surfaces, which GL leaves to the driver).
//
// Asserted, with margin for other llvmpipe builds: coverage equal on all but
// 1e-5 of the pixels, each of those within 0.02 pixel of a projected edge;
// |diff| <= 1e-4 on all but 1e-4 of the pixels; every |diff| > 1e-3 a depth
// tie: both values are grays of surfaces over that pixel whose depths differ
// by at most 1e-4.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "services/extractor/descriptor/render/cpu_rasterizer.h"
#include "services/extractor/descriptor/render/egl_renderer.h"
#include "services/extractor/descriptor/record/views.h"
#include "tests/services/extractor/descriptor/render/render_test_util.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

struct NamedMesh {
  std::string name;
  Mesh mesh;
};

std::vector<NamedMesh> Meshes() {
  std::vector<NamedMesh> meshes = {
      {"icosphere3", testing::Icosphere(3)},
      {"icosphere5", testing::Icosphere(5)},
      {"torus", testing::Torus(0.7, 0.3, 48, 24)},
      {"box", testing::Box({0.5, 0.4, 0.3})},
      {"blob", testing::AsymmetricBlob()},
  };
  for (uint64_t seed : {1, 2, 3}) {
    for (const char* name : {"blob", "box", "torus"}) {
      Mesh m = std::string(name) == "blob"  ? testing::AsymmetricBlob()
               : std::string(name) == "box" ? testing::Box({0.5, 0.4, 0.3})
                                            : testing::Torus(0.7, 0.3, 48, 24);
      Rotate(testing::RandomRotation(seed), m);
      meshes.push_back({std::string(name) + "_rot" + std::to_string(seed), m});
    }
  }
  for (NamedMesh& m : meshes) testing::FitInBall(m.mesh);
  return meshes;
}

struct Projected {
  double x, y;   // window coordinates
  double depth;  // Dot(p, toward_camera)
};

std::vector<Projected> Project(const Mesh& mesh, const ViewCamera& view,
                               int width) {
  std::vector<Projected> out;
  for (const Vec3& p : mesh.vertices) {
    out.push_back({(Dot(p, view.right) + 1) * width / 2,
                   (1 - Dot(p, view.up)) * width / 2,
                   Dot(p, view.toward_camera)});
  }
  return out;
}

double DistanceToSegment(double px, double py, const Projected& a,
                         const Projected& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((px - a.x) * dx + (py - a.y) * dy) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (a.x + t * dx), py - (a.y + t * dy));
}

double DistanceToNearestEdge(const Mesh& mesh, const std::vector<Projected>& p,
                             double x, double y) {
  double best = 1e300;
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      best =
          std::min(best, DistanceToSegment(x, y, p[t[k]], p[t[(k + 1) % 3]]));
    }
  }
  return best;
}

// Gray and depth of every triangle over window point (x, y), with a little
// slack at edges.
struct Surface {
  double gray, depth;
};
std::vector<Surface> SurfacesAt(const Mesh& mesh,
                                const std::vector<Projected>& p,
                                const std::vector<float>& gray, double x,
                                double y) {
  std::vector<Surface> out;
  for (const Triangle& t : mesh.triangles) {
    const Projected &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if (det == 0) continue;
    const double l1 = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) / det;
    const double l2 = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
    const double l0 = 1 - l1 - l2;
    const double slack = -1e-3;
    if (l0 < slack || l1 < slack || l2 < slack) continue;
    out.push_back({l0 * gray[t[0]] + l1 * gray[t[1]] + l2 * gray[t[2]],
                   l0 * a.depth + l1 * b.depth + l2 * c.depth});
  }
  return out;
}

// Whether `a` and `b` are the grays of two surfaces over the point whose
// depths are within `depth_tolerance`.
bool IsDepthTie(const std::vector<Surface>& surfaces, double a, double b,
                double depth_tolerance) {
  for (const Surface& s : surfaces) {
    if (std::abs(s.gray - a) > 1e-3) continue;
    for (const Surface& t : surfaces) {
      if (std::abs(t.gray - b) <= 1e-3 &&
          std::abs(s.depth - t.depth) <= depth_tolerance) {
        return true;
      }
    }
  }
  return false;
}

TEST(RendererAgreement, CpuMatchesEglWithinStatedTolerance) {
  absl::StatusOr<std::unique_ptr<EglRenderer>> egl = EglRenderer::Create();
  if (!egl.ok()) GTEST_SKIP() << "EGL unavailable: " << egl.status();
  CpuRasterizer cpu;
  for (const NamedMesh& named : Meshes()) {
    const Mesh& mesh = named.mesh;
    const std::vector<float> gray = testing::VaryingGray(mesh);
    for (int w : {256, 128, 126}) {
      SCOPED_TRACE(named.name + " W=" + std::to_string(w));
      std::vector<float> from_gl, from_cpu;
      ASSERT_TRUE(
          (*egl)->Render(mesh, gray, w, StandardViews(), &from_gl).ok());
      ASSERT_TRUE(cpu.Render(mesh, gray, w, StandardViews(), &from_cpu).ok());
      ASSERT_EQ(from_gl.size(), from_cpu.size());
      const size_t pixels = from_gl.size();
      size_t coverage_differs = 0, above_1e4 = 0;
      for (size_t i = 0; i < pixels; ++i) {
        const double diff = std::abs(from_gl[i] - from_cpu[i]);
        above_1e4 += diff > 1e-4;
        const bool coverage = (from_gl[i] != 0) != (from_cpu[i] != 0);
        coverage_differs += coverage;
        if (!coverage && diff <= 1e-3) continue;
        const int view = static_cast<int>(i / (static_cast<size_t>(w) * w));
        const int r = static_cast<int>(i / w % w), c = static_cast<int>(i % w);
        const std::vector<Projected> p =
            Project(mesh, StandardViews()[view], w);
        if (coverage) {
          EXPECT_LE(DistanceToNearestEdge(mesh, p, c + 0.5, r + 0.5), 0.02)
              << "coverage differs away from edges at " << ViewName(view)
              << " r=" << r << " c=" << c;
        } else {
          EXPECT_TRUE(IsDepthTie(SurfacesAt(mesh, p, gray, c + 0.5, r + 0.5),
                                 from_gl[i], from_cpu[i], 1e-4))
              << "gl " << from_gl[i] << " vs cpu " << from_cpu[i] << " at "
              << ViewName(view) << " r=" << r << " c=" << c;
        }
      }
      EXPECT_LE(coverage_differs, pixels / 100000);
      EXPECT_LE(above_1e4, pixels / 10000);
    }
  }
}

}  // namespace
}  // namespace radish
