#include "services/extractor/descriptor/render/renderer.h"

#include <algorithm>
#include <cctype>
#include <memory>
#include <string>
#include <utility>

#include "services/extractor/descriptor/render/cpu_rasterizer.h"
#include "services/extractor/descriptor/render/egl_renderer.h"

namespace radish {
namespace {

// GL_RENDERER strings of software rasterisers: for them the CPU rasteriser is
// faster and gives the same images.
bool IsSoftwareRenderer(std::string_view gl_renderer) {
  std::string lower(gl_renderer);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  for (std::string_view name : {"llvmpipe", "softpipe", "swrast", "swr",
                                "software rasterizer", "basic render driver"}) {
    if (lower.find(name) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

std::string_view RendererKindName(RendererKind kind) {
  switch (kind) {
    case RendererKind::kAuto:
      return "auto";
    case RendererKind::kEgl:
      return "egl";
    case RendererKind::kCpu:
      return "cpu";
  }
  return "?";
}

bool ParseRendererKind(std::string_view name, RendererKind* out) {
  for (RendererKind kind :
       {RendererKind::kAuto, RendererKind::kEgl, RendererKind::kCpu}) {
    if (name == RendererKindName(kind)) {
      *out = kind;
      return true;
    }
  }
  return false;
}

absl::StatusOr<std::unique_ptr<Renderer>> CreateRenderer(RendererKind kind) {
  switch (kind) {
    case RendererKind::kCpu:
      return std::make_unique<CpuRasterizer>();
    case RendererKind::kEgl: {
      absl::StatusOr<std::unique_ptr<EglRenderer>> egl = EglRenderer::Create();
      if (!egl.ok()) return egl.status();
      return std::unique_ptr<Renderer>(*std::move(egl));
    }
    case RendererKind::kAuto: {
      // Any EGL failure falls back too: the caller logs Name() to tell.
      absl::StatusOr<std::unique_ptr<EglRenderer>> egl = EglRenderer::Create();
      if (egl.ok() && !IsSoftwareRenderer((*egl)->gl_renderer())) {
        return std::unique_ptr<Renderer>(*std::move(egl));
      }
      return std::make_unique<CpuRasterizer>();
    }
  }
  return absl::InvalidArgumentError("unknown RendererKind");
}

}  // namespace radish
