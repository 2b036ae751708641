// The factory and the kind names (renderer.h).
#include "services/extractor/descriptor/render/renderer.h"

#include <memory>
#include <string>

#include "gtest/gtest.h"
#include "services/extractor/descriptor/render/egl_renderer.h"

namespace radish {
namespace {

TEST(RendererKind, NamesRoundTrip) {
  for (RendererKind kind :
       {RendererKind::kAuto, RendererKind::kEgl, RendererKind::kCpu}) {
    RendererKind parsed = RendererKind::kAuto;
    ASSERT_TRUE(ParseRendererKind(RendererKindName(kind), &parsed));
    EXPECT_EQ(parsed, kind);
  }
  EXPECT_EQ(RendererKindName(RendererKind::kAuto), "auto");
  EXPECT_EQ(RendererKindName(RendererKind::kEgl), "egl");
  EXPECT_EQ(RendererKindName(RendererKind::kCpu), "cpu");
  RendererKind untouched = RendererKind::kCpu;
  EXPECT_FALSE(ParseRendererKind("EGL", &untouched));
  EXPECT_FALSE(ParseRendererKind("", &untouched));
  EXPECT_FALSE(ParseRendererKind("gpu", &untouched));
  EXPECT_EQ(untouched, RendererKind::kCpu);
}

TEST(CreateRenderer, CpuAlwaysWorks) {
  absl::StatusOr<std::unique_ptr<Renderer>> r =
      CreateRenderer(RendererKind::kCpu);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ((*r)->Name(), "cpu");
}

TEST(CreateRenderer, EglGivesEglOrSaysWhyNot) {
  absl::StatusOr<std::unique_ptr<Renderer>> r =
      CreateRenderer(RendererKind::kEgl);
  if (!r.ok()) {
    EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
    EXPECT_FALSE(r.status().message().empty());
    return;
  }
  EXPECT_EQ((*r)->Name().rfind("egl (", 0), 0u) << (*r)->Name();
}

TEST(CreateRenderer, AutoPrefersTheCpuOverASoftwareGl) {
  absl::StatusOr<std::unique_ptr<Renderer>> r =
      CreateRenderer(RendererKind::kAuto);
  ASSERT_TRUE(r.ok()) << r.status();
  absl::StatusOr<std::unique_ptr<EglRenderer>> egl = EglRenderer::Create();
  if (!egl.ok()) {
    EXPECT_EQ((*r)->Name(), "cpu");
    return;
  }
  const std::string& gl = (*egl)->gl_renderer();
  const bool software = gl.find("llvmpipe") != std::string::npos ||
                        gl.find("softpipe") != std::string::npos ||
                        gl.find("SWR") != std::string::npos;
  EXPECT_EQ((*r)->Name(), software ? "cpu" : (*egl)->Name());
}

}  // namespace
}  // namespace radish
