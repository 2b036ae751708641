#include "services/extractor/descriptor/render/egl_display.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace radish {
namespace {

// eglInitialize and eglTerminate are not reference counted, and
// eglGetPlatformDisplay returns the same handle to every caller: count the
// renderers per display so that destroying one leaves the others working.
std::mutex& DisplayMutex() {
  static std::mutex* mutex = new std::mutex;
  return *mutex;
}
std::map<EGLDisplay, int>& DisplayUsers() {
  static auto* users = new std::map<EGLDisplay, int>;
  return *users;
}

}  // namespace

std::string EglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default:
      return absl::StrCat("EGL error 0x", absl::Hex(error));
  }
}

std::string EglFailure(const char* call) {
  return absl::StrCat(call, " failed: ", EglErrorName(eglGetError()));
}

bool HasExtension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::string_view rest(list);
  while (!rest.empty()) {
    const size_t end = std::min(rest.find(' '), rest.size());
    if (rest.substr(0, end) == name) return true;
    rest.remove_prefix(std::min(end + 1, rest.size()));
  }
  return false;
}

absl::Status AcquireDisplay(EGLDisplay display) {
  std::lock_guard<std::mutex> lock(DisplayMutex());
  int& users = DisplayUsers()[display];
  if (users == 0) {
    EGLint major = 0, minor = 0;
    if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
      DisplayUsers().erase(display);
      return absl::UnavailableError(EglFailure("eglInitialize"));
    }
  }
  ++users;
  return absl::OkStatus();
}

void ReleaseDisplay(EGLDisplay display) {
  std::lock_guard<std::mutex> lock(DisplayMutex());
  auto it = DisplayUsers().find(display);
  if (it == DisplayUsers().end()) return;
  if (--it->second == 0) {
    eglTerminate(display);
    DisplayUsers().erase(it);
  }
}

std::vector<DisplayCandidate> DisplayCandidates() {
  std::vector<DisplayCandidate> candidates;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const bool platform_base = HasExtension(client, "EGL_EXT_platform_base");
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(
      eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (platform_base && query_devices != nullptr &&
      HasExtension(client, "EGL_EXT_platform_device") &&
      (HasExtension(client, "EGL_EXT_device_enumeration") ||
       HasExtension(client, "EGL_EXT_device_base"))) {
    EGLint count = 0;
    if (query_devices(0, nullptr, &count) == EGL_TRUE && count > 0) {
      std::vector<EGLDeviceEXT> devices(count);
      if (query_devices(count, devices.data(), &count) == EGL_TRUE) {
        std::vector<DisplayCandidate> software;
        for (EGLint i = 0; i < count; ++i) {
          const char* extensions =
              query_device_string != nullptr
                  ? query_device_string(devices[i], EGL_EXTENSIONS)
                  : nullptr;
          DisplayCandidate c{absl::StrCat("EGL device ", i),
                             EGL_PLATFORM_DEVICE_EXT, devices[i]};
          if (HasExtension(extensions, "EGL_MESA_device_software")) {
            software.push_back(std::move(c));
          } else {
            candidates.push_back(std::move(c));
          }
        }
        for (DisplayCandidate& c : software) candidates.push_back(std::move(c));
      }
    }
  }
  if (platform_base && HasExtension(client, "EGL_MESA_platform_surfaceless")) {
    candidates.push_back(
        {"surfaceless", EGL_PLATFORM_SURFACELESS_MESA, nullptr});
  }
  candidates.push_back({"default", 0, nullptr});
  return candidates;
}

EGLDisplay GetDisplay(const DisplayCandidate& c) {
  if (c.platform == 0) return eglGetDisplay(EGL_DEFAULT_DISPLAY);
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) return EGL_NO_DISPLAY;
  return get_platform_display(c.platform, c.native, nullptr);
}

absl::Status CreateContext(EGLDisplay display, EGLSurface* surface,
                           EGLContext* context) {
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  const char* version = eglQueryString(display, EGL_VERSION);
  const bool egl15 = version != nullptr && std::string_view(version) >= "1.5";
  if (!egl15 && !HasExtension(extensions, "EGL_KHR_create_context")) {
    return absl::UnavailableError(
        "neither EGL 1.5 nor EGL_KHR_create_context: no core profile");
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    return absl::UnavailableError(EglFailure("eglBindAPI(EGL_OPENGL_API)"));
  }
  const bool surfaceless =
      HasExtension(extensions, "EGL_KHR_surfaceless_context");
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                                   EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint config_count = 0;
  if (eglChooseConfig(display, config_attribs, &config, 1, &config_count) !=
      EGL_TRUE) {
    return absl::UnavailableError(EglFailure("eglChooseConfig"));
  }
  if (config_count == 0) {
    if (!surfaceless ||
        !HasExtension(extensions, "EGL_KHR_no_config_context")) {
      return absl::UnavailableError(
          "eglChooseConfig found no OpenGL pbuffer config");
    }
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    3,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  *context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (*context == EGL_NO_CONTEXT) {
    return absl::UnavailableError(
        EglFailure("eglCreateContext (OpenGL 3.3 core)"));
  }
  *surface = EGL_NO_SURFACE;
  if (!surfaceless) {
    const EGLint pbuffer_attribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    *surface = eglCreatePbufferSurface(display, config, pbuffer_attribs);
    if (*surface == EGL_NO_SURFACE) {
      std::string error = EglFailure("eglCreatePbufferSurface");
      eglDestroyContext(display, *context);
      *context = EGL_NO_CONTEXT;
      return absl::UnavailableError(error);
    }
  }
  if (eglMakeCurrent(display, *surface, *surface, *context) != EGL_TRUE) {
    std::string error = EglFailure("eglMakeCurrent");
    if (*surface != EGL_NO_SURFACE) eglDestroySurface(display, *surface);
    eglDestroyContext(display, *context);
    *surface = EGL_NO_SURFACE;
    *context = EGL_NO_CONTEXT;
    return absl::UnavailableError(error);
  }
  return absl::OkStatus();
}

}  // namespace radish
