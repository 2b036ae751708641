#include "services/extractor/descriptor/render/egl_renderer.h"

// egl_display.h brings EGL's headers, without X11.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <climits>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/extractor/descriptor/render/egl_display.h"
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
