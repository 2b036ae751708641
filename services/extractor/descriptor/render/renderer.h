// The renderer seam: draws a gray-coloured triangle soup from the standard
// views (spec §1.6) into float images.
//
// Implementations: EglRenderer (EGL offscreen: a GPU driver where present,
// Mesa's llvmpipe otherwise) and CpuRasterizer (purpose-built, for CPU-only
// machines). Both follow the conventions of views.h and cpu_rasterizer.h, and
// renderer_agreement_test.cc states how closely their images agree.
//
// Thread-safety: a Renderer is used by one thread at a time. The EGL one binds
// its context to the thread that created it: Render() on another thread
// returns FailedPreconditionError unless the thread holding it called
// EglRenderer::ReleaseCurrent() first. Create one per worker thread and keep
// it for the thread's lifetime.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDERER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDERER_H_

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/record/views.h"

namespace radish {

class Renderer {
 public:
  virtual ~Renderer() = default;

  // For logs and stats, e.g. "cpu" or "egl (llvmpipe (LLVM 15.0.6, 256 bits))".
  virtual std::string Name() const = 0;

  // Renders `views` of the mesh (vertices inside the unit ball) at
  // width x width: depth test on, no culling, no lighting, no anti-aliasing,
  // background 0, gray[v] (in [0, 1]) interpolated across each triangle and
  // kept in [0, 1]. `images` is resized to views.size() * width * width
  // floats, view-major, each image laid out as views.h says.
  // gray.size() == mesh.vertices.size(). Errors: InvalidArgumentError for a
  // bad width, gray of the wrong size or a triangle naming a missing vertex.
  virtual absl::Status Render(const Mesh& mesh, std::span<const float> gray,
                              int width, std::span<const ViewCamera> views,
                              std::vector<float>* images) = 0;
};

enum class RendererKind {
  kAuto,  // EGL on a GPU driver; the CPU rasteriser when EGL is software-only
          // or missing
  kEgl,   // EGL whatever its driver (llvmpipe included)
  kCpu,
};

std::string_view RendererKindName(RendererKind kind);  // "auto", "egl", "cpu"
bool ParseRendererKind(std::string_view name, RendererKind* out);

// Errors: UnavailableError when EGL is asked for and no display, config or
// context can be had (the message says which call failed).
absl::StatusOr<std::unique_ptr<Renderer>> CreateRenderer(RendererKind kind);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_RENDERER_H_
