// Helpers shared by the renderer tests: renderers by name, meshes placed in
// window coordinates, and small image queries.
#ifndef RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDER_TEST_UTIL_H_
#define RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDER_TEST_UTIL_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/render/cpu_rasterizer.h"
#include "services/extractor/descriptor/render/egl_renderer.h"
#include "services/extractor/descriptor/render/renderer.h"
#include "services/extractor/descriptor/record/views.h"

namespace radish::testing {

// "cpu" or "egl"; the EGL one fails with the reason where EGL is missing.
inline absl::StatusOr<std::unique_ptr<Renderer>> MakeRenderer(
    const std::string& kind) {
  if (kind == "cpu") return std::make_unique<CpuRasterizer>();
  absl::StatusOr<std::unique_ptr<EglRenderer>> egl = EglRenderer::Create();
  if (!egl.ok()) return egl.status();
  return std::unique_ptr<Renderer>(std::move(*egl));
}

// View 6 looks along -z with right = +x and up = +y, so a point at window
// coordinates (x, y) (x along columns, y down the rows, pixel (r, c) centred
// at (c + 0.5, r + 0.5)) is (2x/W - 1, 1 - 2y/W, depth).
inline const ViewCamera& FrontView() { return StandardViews()[6]; }

inline Vec3 AtWindow(double x, double y, int width, double depth = 0) {
  return {2 * x / width - 1, 1 - 2 * y / width, depth};
}

// The point whose projection in `view` is window (x, y), at `depth` along
// toward_camera.
inline Vec3 AtWindowIn(const ViewCamera& view, double x, double y, int width,
                       double depth = 0) {
  const double sx = 2 * x / width - 1, sy = 1 - 2 * y / width;
  return sx * view.right + sy * view.up + depth * view.toward_camera;
}

// Renders one view; returns width * width floats.
inline absl::StatusOr<std::vector<float>> RenderOne(Renderer& renderer,
                                                    const Mesh& mesh,
                                                    std::span<const float> gray,
                                                    int width,
                                                    const ViewCamera& view) {
  std::vector<float> image;
  if (absl::Status s = renderer.Render(
          mesh, gray, width, std::span<const ViewCamera>(&view, 1), &image);
      !s.ok()) {
    return s;
  }
  return image;
}

inline std::vector<float> Constant(const Mesh& mesh, float gray) {
  return std::vector<float>(mesh.vertices.size(), gray);
}

// A smooth gray in [0.1, 1] that varies over the mesh, so that covered
// pixels are never 0 and interpolation errors show.
inline std::vector<float> VaryingGray(const Mesh& mesh) {
  const Vec3 origin{0.35, -0.25, 0.15};
  std::vector<float> gray(mesh.vertices.size());
  double max_distance = 0;
  for (const Vec3& v : mesh.vertices) {
    max_distance = std::max(max_distance, Norm(v - origin));
  }
  for (size_t i = 0; i < gray.size(); ++i) {
    gray[i] = static_cast<float>(0.1 + 0.9 * Norm(mesh.vertices[i] - origin) /
                                           max_distance);
  }
  return gray;
}

// Scales the mesh about the origin so that its farthest vertex is at
// `radius`, inside the unit ball as the renderers require.
inline void FitInBall(Mesh& mesh, double radius = 0.98) {
  double r = 0;
  for (const Vec3& v : mesh.vertices) r = std::max(r, Norm(v));
  for (Vec3& v : mesh.vertices) v = (radius / r) * v;
}

inline int CountCovered(const std::vector<float>& image) {
  return static_cast<int>(std::count_if(image.begin(), image.end(),
                                        [](float v) { return v != 0; }));
}

}  // namespace radish::testing

#endif  // RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDER_TEST_UTIL_H_
