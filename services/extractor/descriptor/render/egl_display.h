// Finding a headless EGL display and making an OpenGL context on it, for
// EglRenderer: which displays to try in which order, reference-counted
// eglInitialize/eglTerminate, and EGL's errors by name.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_EGL_DISPLAY_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_EGL_DISPLAY_H_

// Keep X11 out: its macros (Status, None, ...) clash with ours.
#define EGL_NO_X11 1
#define MESA_EGL_NO_X11_HEADERS 1
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"

namespace radish {

// "EGL_BAD_MATCH" and the like; "EGL error 0x..." for an unknown code.
std::string EglErrorName(EGLint error);

// "<call> failed: <eglGetError()>".
std::string EglFailure(const char* call);

// Whether the space-separated extension `list` (may be null) has `name`.
bool HasExtension(const char* list, std::string_view name);

// A display to try: where it comes from ("EGL device 0", "surfaceless",
// "default") and how to get it.
struct DisplayCandidate {
  std::string source;
  EGLenum platform;  // 0 for eglGetDisplay(EGL_DEFAULT_DISPLAY)
  void* native;
};

// EGL devices first (hardware before Mesa's software device), then Mesa's
// surfaceless platform, then the default display.
std::vector<DisplayCandidate> DisplayCandidates();

// EGL_NO_DISPLAY when the candidate's platform cannot give one.
EGLDisplay GetDisplay(const DisplayCandidate& c);

// eglInitialize and eglTerminate are not reference counted, and
// eglGetPlatformDisplay returns the same handle to every caller: every
// renderer acquires its display and releases it once, and the last release
// terminates it. Thread-safe.
absl::Status AcquireDisplay(EGLDisplay display);
void ReleaseDisplay(EGLDisplay display);

// On an initialised display: a core 3.3+ context, current on this thread,
// with no surface where EGL_KHR_surfaceless_context allows, else a 1x1
// pbuffer. UnavailableError naming what failed.
absl::Status CreateContext(EGLDisplay display, EGLSurface* surface,
                           EGLContext* context);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_EGL_DISPLAY_H_
