// EglRenderer: draws the views with OpenGL 3.3 core through EGL, offscreen and
// without a display: on a GPU through an EGL device where the driver offers
// one (NVIDIA headless included), else on Mesa's surfaceless platform
// (llvmpipe on a machine without a GPU), else on the default display.
//
// Projection (the vertex shader): clip = (Dot(p, right), -Dot(p, up),
// -Dot(p, toward_camera) / 2, 1). Negating y makes GL's row 0 (its bottom) the
// image's top row, so glReadPixels gives views.h's layout with no copy;
// halving z keeps the unit ball well inside the depth range, and depth
// clamping makes clipping in z impossible (as in the CPU rasteriser).
//
// Threads: each renderer owns one GL context, made current on the thread
// that creates it. Render() makes it current on the calling thread when it is
// not; EGL refuses that while the context is still current on another thread,
// and Render() then returns FailedPreconditionError. To hand a renderer to
// another thread, call ReleaseCurrent() on the thread that holds it first.
// Renderers on different threads run concurrently. Destroy a renderer on the
// thread where it is current (or after ReleaseCurrent()).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_EGL_RENDERER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_EGL_RENDERER_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/render/renderer.h"
#include "services/extractor/descriptor/record/views.h"

namespace radish {

class EglRenderer final : public Renderer {
 public:
  // Opens a display, creates the context, shaders and buffers. Errors:
  // UnavailableError naming, for each display tried, the call that failed.
  static absl::StatusOr<std::unique_ptr<EglRenderer>> Create();

  EglRenderer(const EglRenderer&) = delete;
  EglRenderer& operator=(const EglRenderer&) = delete;
  ~EglRenderer() override;

  // "egl (" + GL_RENDERER + ")".
  std::string Name() const override;

  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& gl_renderer() const { return gl_renderer_; }
  // Which display was opened: "EGL device 0", "surfaceless" or "default".
  const std::string& display_source() const { return display_source_; }

  // Errors: InvalidArgumentError for bad inputs (as CpuRasterizer) or a width
  // above the driver's limit; FailedPreconditionError when the context is
  // current on another thread; InternalError naming a GL call that failed.
  absl::Status Render(const Mesh& mesh, std::span<const float> gray, int width,
                      std::span<const ViewCamera> views,
                      std::vector<float>* images) override;

  // Unbinds the context from the calling thread (a no-op where it is not
  // current), so that another thread may Render().
  absl::Status ReleaseCurrent();

 private:
  EglRenderer() = default;

  absl::Status MakeCurrent();
  absl::Status InitGl();
  absl::Status EnsureFramebuffer(int width);
  absl::Status EnsurePackBuffer(size_t bytes);

  // EGL handles as void* so that this header needs no EGL (or X11) headers.
  void* display_ = nullptr;
  void* surface_ = nullptr;  // a 1x1 pbuffer, or null (surfaceless)
  void* context_ = nullptr;
  std::string gl_renderer_;
  std::string display_source_;

  // GL object names; 0 when not created.
  uint32_t program_ = 0;
  int32_t basis_location_ = -1;
  uint32_t vertex_array_ = 0;
  uint32_t vertex_buffer_ = 0;
  uint32_t index_buffer_ = 0;
  uint32_t framebuffer_ = 0;
  uint32_t color_buffer_ = 0;
  uint32_t depth_buffer_ = 0;
  uint32_t pack_buffer_ = 0;
  int framebuffer_width_ = 0;
  size_t pack_buffer_bytes_ = 0;
  int max_width_ = 0;

  std::vector<float> vertex_data_;  // x, y, z, gray per vertex; reused
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_EGL_RENDERER_H_
