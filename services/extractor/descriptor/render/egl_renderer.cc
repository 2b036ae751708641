#include "services/extractor/descriptor/render/egl_renderer.h"

// Keep X11 out: its macros (Status, None, ...) clash with ours.
#define EGL_NO_X11 1
#define MESA_EGL_NO_X11_HEADERS 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <climits>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/extractor/descriptor/render/render_inputs.h"

namespace radish {
namespace {

static_assert(sizeof(Triangle) == 3 * sizeof(GLuint),
              "triangles are uploaded as they are, as GL_UNSIGNED_INT");

constexpr char kVertexShader[] = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in float a_gray;
// Columns: right, up, toward_camera.
uniform mat3 u_basis;
out float v_gray;
void main() {
  vec3 q = a_position * u_basis;
  gl_Position = vec4(q.x, -q.y, -0.5 * q.z, 1.0);
  v_gray = a_gray;
}
)";

constexpr char kFragmentShader[] = R"(#version 330 core
in float v_gray;
layout(location = 0) out float o_gray;
// Near a sliver's edge the interpolation can overshoot; keep [0, 1].
void main() { o_gray = clamp(v_gray, 0.0, 1.0); }
)";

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

// "<call> failed: <eglGetError()>".
std::string EglFailure(const char* call) {
  return absl::StrCat(call, " failed: ", EglErrorName(eglGetError()));
}

std::string GlErrorName(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return absl::StrCat("GL error 0x", absl::Hex(error));
  }
}

// InternalError naming `call` if GL recorded an error since the last check.
absl::Status CheckGl(const char* call) {
  GLenum error = glGetError();
  if (error == GL_NO_ERROR) return absl::OkStatus();
  std::vector<std::string> names;
  // GL may hold several flags; drain them so the next check starts clean.
  for (int i = 0; i < 8 && error != GL_NO_ERROR; ++i) {
    names.push_back(GlErrorName(error));
    error = glGetError();
  }
  return absl::InternalError(
      absl::StrCat(call, " failed: ", absl::StrJoin(names, ", ")));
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

struct DisplayCandidate {
  std::string source;
  EGLenum platform;  // 0 for eglGetDisplay(EGL_DEFAULT_DISPLAY)
  void* native;
};

// EGL devices first (hardware before Mesa's software device), then Mesa's
// surfaceless platform, then the default display.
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

// On an initialised display: a core 3.3+ context, current on this thread,
// with no surface where EGL_KHR_surfaceless_context allows, else a 1x1
// pbuffer.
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

absl::StatusOr<GLuint> CompileShader(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  if (shader == 0) {
    absl::Status s = CheckGl("glCreateShader");
    return s.ok() ? absl::InternalError("glCreateShader returned 0") : s;
  }
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[1024] = {};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    glDeleteShader(shader);
    return absl::InternalError(absl::StrCat("glCompileShader failed: ", log));
  }
  if (absl::Status s = CheckGl("glCompileShader"); !s.ok()) return s;
  return shader;
}

}  // namespace

absl::StatusOr<std::unique_ptr<EglRenderer>> EglRenderer::Create() {
  std::vector<std::string> failures;
  for (const DisplayCandidate& candidate : DisplayCandidates()) {
    EGLDisplay display = GetDisplay(candidate);
    if (display == EGL_NO_DISPLAY) {
      failures.push_back(absl::StrCat(
          candidate.source, ": ",
          EglFailure(candidate.platform == 0 ? "eglGetDisplay"
                                             : "eglGetPlatformDisplayEXT")));
      continue;
    }
    if (absl::Status s = AcquireDisplay(display); !s.ok()) {
      failures.push_back(absl::StrCat(candidate.source, ": ", s.message()));
      continue;
    }
    EGLSurface surface = EGL_NO_SURFACE;
    EGLContext context = EGL_NO_CONTEXT;
    if (absl::Status s = CreateContext(display, &surface, &context); !s.ok()) {
      ReleaseDisplay(display);
      failures.push_back(absl::StrCat(candidate.source, ": ", s.message()));
      continue;
    }
    std::unique_ptr<EglRenderer> renderer(new EglRenderer);
    renderer->display_ = display;
    renderer->surface_ = surface;
    renderer->context_ = context;
    renderer->display_source_ = candidate.source;
    if (absl::Status s = renderer->InitGl(); !s.ok()) {
      // The destructor releases the context and the display.
      failures.push_back(absl::StrCat(candidate.source, ": ", s.message()));
      continue;
    }
    return renderer;
  }
  return absl::UnavailableError(
      absl::StrCat("no EGL display gives an OpenGL 3.3 core context: ",
                   absl::StrJoin(failures, "; ")));
}

EglRenderer::~EglRenderer() {
  if (context_ != nullptr) {
    eglBindAPI(EGL_OPENGL_API);
    if (eglGetCurrentContext() == context_) {
      // Objects die with the context anyway; deleting them while it is
      // current returns their memory now.
      glDeleteProgram(program_);
      glDeleteVertexArrays(1, &vertex_array_);
      glDeleteBuffers(1, &vertex_buffer_);
      glDeleteBuffers(1, &index_buffer_);
      glDeleteBuffers(1, &pack_buffer_);
      glDeleteFramebuffers(1, &framebuffer_);
      glDeleteRenderbuffers(1, &color_buffer_);
      glDeleteRenderbuffers(1, &depth_buffer_);
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    eglDestroyContext(display_, context_);
  }
  if (surface_ != nullptr) eglDestroySurface(display_, surface_);
  if (display_ != nullptr) ReleaseDisplay(display_);
}

std::string EglRenderer::Name() const {
  return absl::StrCat("egl (", gl_renderer_, ")");
}

absl::Status EglRenderer::MakeCurrent() {
  // The current context is per thread and per client API.
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    return absl::InternalError(EglFailure("eglBindAPI(EGL_OPENGL_API)"));
  }
  if (eglGetCurrentContext() == context_) return absl::OkStatus();
  if (eglMakeCurrent(display_, surface_, surface_, context_) == EGL_TRUE) {
    return absl::OkStatus();
  }
  const EGLint error = eglGetError();
  if (error == EGL_BAD_ACCESS) {
    return absl::FailedPreconditionError(
        "the renderer's EGL context is current on another thread; call "
        "ReleaseCurrent() there first, or create one renderer per thread");
  }
  return absl::InternalError(
      absl::StrCat("eglMakeCurrent failed: ", EglErrorName(error)));
}

absl::Status EglRenderer::ReleaseCurrent() {
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    return absl::InternalError(EglFailure("eglBindAPI(EGL_OPENGL_API)"));
  }
  if (eglGetCurrentContext() != context_) return absl::OkStatus();
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE,
                     EGL_NO_CONTEXT) != EGL_TRUE) {
    return absl::InternalError(EglFailure("eglMakeCurrent(EGL_NO_CONTEXT)"));
  }
  return absl::OkStatus();
}

absl::Status EglRenderer::InitGl() {
  const GLubyte* renderer = glGetString(GL_RENDERER);
  if (absl::Status s = CheckGl("glGetString(GL_RENDERER)"); !s.ok()) return s;
  gl_renderer_ =
      renderer != nullptr ? reinterpret_cast<const char*>(renderer) : "?";

  GLint max_renderbuffer = 0;
  GLint max_viewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_renderbuffer);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
  if (absl::Status s = CheckGl("glGetIntegerv"); !s.ok()) return s;
  max_width_ = std::min({max_renderbuffer, max_viewport[0], max_viewport[1]});

  absl::StatusOr<GLuint> vs = CompileShader(GL_VERTEX_SHADER, kVertexShader);
  if (!vs.ok()) return vs.status();
  absl::StatusOr<GLuint> fs =
      CompileShader(GL_FRAGMENT_SHADER, kFragmentShader);
  if (!fs.ok()) {
    glDeleteShader(*vs);
    return fs.status();
  }
  program_ = glCreateProgram();
  glAttachShader(program_, *vs);
  glAttachShader(program_, *fs);
  glLinkProgram(program_);
  // The program keeps the shaders alive while it needs them.
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint linked = GL_FALSE;
  glGetProgramiv(program_, GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE) {
    char log[1024] = {};
    glGetProgramInfoLog(program_, sizeof(log), nullptr, log);
    return absl::InternalError(absl::StrCat("glLinkProgram failed: ", log));
  }
  if (absl::Status s = CheckGl("glLinkProgram"); !s.ok()) return s;
  glUseProgram(program_);
  basis_location_ = glGetUniformLocation(program_, "u_basis");
  if (absl::Status s = CheckGl("glUseProgram"); !s.ok()) return s;
  if (basis_location_ < 0) {
    return absl::InternalError("glGetUniformLocation(u_basis) found nothing");
  }

  glGenVertexArrays(1, &vertex_array_);
  glBindVertexArray(vertex_array_);
  glGenBuffers(1, &vertex_buffer_);
  glGenBuffers(1, &index_buffer_);
  glGenBuffers(1, &pack_buffer_);
  glBindBuffer(GL_ARRAY_BUFFER, vertex_buffer_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer_);  // kept by the VAO
  glBindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffer_);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  if (absl::Status s = CheckGl("vertex array setup"); !s.ok()) return s;

  glGenFramebuffers(1, &framebuffer_);
  glGenRenderbuffers(1, &color_buffer_);
  glGenRenderbuffers(1, &depth_buffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  if (absl::Status s = CheckGl("glBindFramebuffer"); !s.ok()) return s;

  // Fixed state: depth test "less" (the first-drawn of equal depths wins),
  // no culling, blending, dithering or multisampling; no clipping in z.
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_MULTISAMPLE);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_CLAMP);
  glClearColor(0, 0, 0, 0);
  glClearDepth(1.0);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  return CheckGl("render state setup");
}

absl::Status EglRenderer::EnsureFramebuffer(int width) {
  if (width == framebuffer_width_) return absl::OkStatus();
  glBindRenderbuffer(GL_RENDERBUFFER, color_buffer_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, width, width);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_buffer_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, width);
  if (absl::Status s = CheckGl("glRenderbufferStorage"); !s.ok()) return s;
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0,
                            GL_RENDERBUFFER, color_buffer_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT,
                            GL_RENDERBUFFER, depth_buffer_);
  if (absl::Status s = CheckGl("glFramebufferRenderbuffer"); !s.ok()) return s;
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    return absl::InternalError(
        absl::StrCat("glCheckFramebufferStatus: R32F + DEPTH32F framebuffer "
                     "of width ",
                     width, " is incomplete (0x", absl::Hex(status), ")"));
  }
  glViewport(0, 0, width, width);
  if (absl::Status s = CheckGl("glViewport"); !s.ok()) return s;
  framebuffer_width_ = width;
  return absl::OkStatus();
}

absl::Status EglRenderer::EnsurePackBuffer(size_t bytes) {
  if (bytes <= pack_buffer_bytes_) return absl::OkStatus();
  glBufferData(GL_PIXEL_PACK_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr,
               GL_STREAM_READ);
  if (absl::Status s = CheckGl("glBufferData(GL_PIXEL_PACK_BUFFER)"); !s.ok()) {
    pack_buffer_bytes_ = 0;
    return s;
  }
  pack_buffer_bytes_ = bytes;
  return absl::OkStatus();
}

absl::Status EglRenderer::Render(const Mesh& mesh, std::span<const float> gray,
                                 int width, std::span<const ViewCamera> views,
                                 std::vector<float>* images) {
  if (absl::Status s = CheckRenderInputs(mesh, gray, width, max_width_);
      !s.ok()) {
    return s;
  }
  if (mesh.triangles.size() > static_cast<size_t>(INT_MAX / 3)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "mesh has ", mesh.triangles.size(), " triangles, more than GL draws"));
  }
  if (absl::Status s = MakeCurrent(); !s.ok()) return s;
  const size_t pixels = static_cast<size_t>(width) * width;
  images->resize(views.size() * pixels);
  if (views.empty()) return absl::OkStatus();
  if (absl::Status s = EnsureFramebuffer(width); !s.ok()) return s;

  vertex_data_.resize(4 * mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& p = mesh.vertices[i];
    vertex_data_[4 * i + 0] = static_cast<float>(p.x);
    vertex_data_[4 * i + 1] = static_cast<float>(p.y);
    vertex_data_[4 * i + 2] = static_cast<float>(p.z);
    vertex_data_[4 * i + 3] = gray[i];
  }
  // Fresh storage per mesh: the driver need not wait for the last draw.
  glBufferData(GL_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(vertex_data_.size() * sizeof(float)),
               vertex_data_.data(), GL_STREAM_DRAW);
  if (absl::Status s = CheckGl("glBufferData(GL_ARRAY_BUFFER)"); !s.ok()) {
    return s;
  }
  glBufferData(
      GL_ELEMENT_ARRAY_BUFFER,
      static_cast<GLsizeiptr>(mesh.triangles.size() * sizeof(Triangle)),
      mesh.triangles.data(), GL_STREAM_DRAW);
  if (absl::Status s = CheckGl("glBufferData(GL_ELEMENT_ARRAY_BUFFER)");
      !s.ok()) {
    return s;
  }
  const size_t bytes = views.size() * pixels * sizeof(float);
  if (absl::Status s = EnsurePackBuffer(bytes); !s.ok()) return s;

  const GLsizei index_count = static_cast<GLsizei>(3 * mesh.triangles.size());
  for (size_t i = 0; i < views.size(); ++i) {
    const ViewCamera& v = views[i];
    const GLfloat basis[9] = {static_cast<GLfloat>(v.right.x),
                              static_cast<GLfloat>(v.right.y),
                              static_cast<GLfloat>(v.right.z),
                              static_cast<GLfloat>(v.up.x),
                              static_cast<GLfloat>(v.up.y),
                              static_cast<GLfloat>(v.up.z),
                              static_cast<GLfloat>(v.toward_camera.x),
                              static_cast<GLfloat>(v.toward_camera.y),
                              static_cast<GLfloat>(v.toward_camera.z)};
    glUniformMatrix3fv(basis_location_, 1, GL_FALSE, basis);
    if (absl::Status s = CheckGl("glUniformMatrix3fv"); !s.ok()) return s;
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (absl::Status s = CheckGl("glClear"); !s.ok()) return s;
    if (index_count > 0) {
      glDrawElements(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr);
      if (absl::Status s = CheckGl("glDrawElements"); !s.ok()) return s;
    }
    // Into the pack buffer: no wait here, one for all views below.
    glReadPixels(0, 0, width, width, GL_RED, GL_FLOAT,
                 reinterpret_cast<void*>(i * pixels * sizeof(float)));
    if (absl::Status s = CheckGl("glReadPixels"); !s.ok()) return s;
  }
  glGetBufferSubData(GL_PIXEL_PACK_BUFFER, 0, static_cast<GLsizeiptr>(bytes),
                     images->data());
  return CheckGl("glGetBufferSubData(GL_PIXEL_PACK_BUFFER)");
}

}  // namespace radish
