// CpuRasterizer: a purpose-built scan converter that draws the views the way
// OpenGL does in the EGL renderer (measured against Mesa's llvmpipe), so that
// its images can stand in for the EGL ones (spec §1.6 allows it where a test
// shows they agree: renderer_agreement_test.cc states the tolerance).
//
// Conventions, all as GL with the EGL renderer's projection:
//  - window coordinates: x = (sx + 1) W/2 grows with the column, y = (1 - sy)
//    W/2 grows with the row; pixel (r, c) has its centre at (c + 0.5, r + 0.5);
//  - vertices projected in float as the vertex shader does, snapped to 1/256
//    pixel (llvmpipe's 8 sub-pixel bits); edge functions are exact integers,
//    so coverage is watertight;
//  - the top-left rule in image coordinates: a centre exactly on an edge
//    belongs to the triangle to the edge's right (larger x) or, for an edge
//    along a row, to the one below it (larger y). Shared edges are drawn once
//    and a vertex on a pixel centre colours it once. (GL leaves the rule to
//    the driver; llvmpipe draws our framebuffer this way.)
//  - depth test "less" on GL's window depth 0.5 - Dot(p, toward_camera) / 4,
//    rounded as GL rounds it, so the first-drawn triangle wins ties; no
//    culling and no clipping (the mesh is inside the unit ball);
//  - gray interpolated linearly in screen space from the unsnapped positions
//    (exact for an orthographic projection), at the pixel centre, clamped to
//    the triangle's vertex range (a centre up to 1/512 pixel outside a
//    sliver would otherwise overshoot; the EGL renderer clamps to [0, 1]);
//  - no anti-aliasing, background 0.
// Speed: transform once per view, then per triangle a box walk over edge
// functions, 8 pixels at a time with AVX2 where the CPU has it (and the width
// is a multiple of 8), else 4 with SSE2; one float depth buffer reused,
// cleared only over the mesh's box. A view and its opposite (right and
// toward_camera negated, as in StandardAndOppositeViews) see mirrored
// images: they are drawn in one pass that shares each triangle's coverage,
// and give bit for bit the images each view gives alone. A triangle whose
// coverage might not mirror exactly (a vertex whose snapped position does not,
// or a pixel centre on an edge, where the top-left rule picks the other side)
// is drawn into each view on its own.
//
// Thread-safety: one thread at a time (it keeps scratch buffers between
// calls); it never spawns threads. Create one per worker.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_CPU_RASTERIZER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_CPU_RASTERIZER_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/record/views.h"
#include "services/extractor/descriptor/render/renderer.h"

namespace radish {
namespace raster_internal {

// A vertex in one view.
struct Projected {
  int32_t fixed_x, fixed_y;  // window coordinates snapped to 1/256 pixel
  float x, y;                // window coordinates, pixels
  float depth;               // GL's window depth, 0.5 - Dot(p, toward) / 4
  float gray;
};

}  // namespace raster_internal

class CpuRasterizer final : public Renderer {
 public:
  // The pixel loops, narrowest first. Every one draws the same images, bit for
  // bit; tests compare them by capping the widest one used.
  enum class PixelLoop { kScalar, kSse2, kAvx2 };

  // Uses the widest loop up to `widest` that the CPU and the view allow.
  explicit CpuRasterizer(PixelLoop widest = PixelLoop::kAvx2);

  std::string Name() const override { return "cpu"; }

  // Errors: InvalidArgumentError for a width outside [1, 16384], gray of the
  // wrong size or a triangle naming a vertex that does not exist.
  absl::Status Render(const Mesh& mesh, std::span<const float> gray, int width,
                      std::span<const ViewCamera> views,
                      std::vector<float>* images) override;

 private:
  // Draws one view into `image` (width * width floats, already zero).
  void RenderView(const Mesh& mesh, int width, const ViewCamera& view,
                  float* image);
  // Draws `front` and its opposite `back` into their images in one pass.
  void RenderPair(const Mesh& mesh, int width, const ViewCamera& front,
                  const ViewCamera& back, float* front_image,
                  float* back_image);

  PixelLoop widest_;  // `widest`, less what the CPU lacks
  // Kept between calls so that a call allocates nothing in steady state.
  std::vector<float> positions_;  // x, y, z per vertex, as float like GL's
  std::vector<raster_internal::Projected> projected_;
  // The opposite views' (RenderPair); their grays are set by Render.
  std::vector<raster_internal::Projected> back_projected_;
  std::vector<float> depth_;  // window depth of the nearest surface so far
  std::vector<float> back_depth_;
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_CPU_RASTERIZER_H_
