#include "egl_common.h"

#include <cstring>
#include "signcom/core/strfmt.h"

#include <GLES3/gl3.h>

namespace signcom::platform::detail {

bool has_extension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::string_view rest(list);
  while (!rest.empty()) {
    const std::size_t end = rest.find(' ');
    if (rest.substr(0, end) == name) return true;
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  return false;
}

const EglClient& egl_client() {
  static const EglClient client = [] {
    EglClient c;
    const char* ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    c.ext_platform_base = has_extension(ext, "EGL_EXT_platform_base");
    c.mesa_platform_surfaceless = has_extension(ext, "EGL_MESA_platform_surfaceless");
    c.khr_platform_x11 =
        has_extension(ext, "EGL_KHR_platform_x11") || has_extension(ext, "EGL_EXT_platform_x11");
    c.khr_platform_gbm =
        has_extension(ext, "EGL_KHR_platform_gbm") || has_extension(ext, "EGL_MESA_platform_gbm");
    if (c.ext_platform_base) {
      c.get_platform_display =
          reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
      c.create_platform_window_surface = reinterpret_cast<PFNEGLCREATEPLATFORMWINDOWSURFACEEXTPROC>(
          eglGetProcAddress("eglCreatePlatformWindowSurfaceEXT"));
    }
    return c;
  }();
  return client;
}

std::string egl_error_name(EGLint error) {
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
      return strfmt("EGL error 0x{:x}", error);
  }
}

Result<EglSetup> create_context(EGLDisplay display, EGLint surface_type, EGLint visual_id,
                                const char* where) {
  EglSetup s;
  EGLint major = 0;
  EGLint minor = 0;
  if (display == EGL_NO_DISPLAY || eglInitialize(display, &major, &minor) != EGL_TRUE) {
    return fail(ErrorCode::io, where, strfmt("eglInitialize failed: {}", egl_error_name(eglGetError())));
  }
  s.display = display;
  if (eglBindAPI(EGL_OPENGL_ES_API) != EGL_TRUE) {
    destroy_context(s);
    return fail(ErrorCode::unsupported, where, "eglBindAPI(EGL_OPENGL_ES_API) failed");
  }
  const EGLint attribs[] = {EGL_RENDERABLE_TYPE,
                            EGL_OPENGL_ES3_BIT,
                            EGL_SURFACE_TYPE,
                            surface_type,
                            EGL_RED_SIZE,
                            8,
                            EGL_GREEN_SIZE,
                            8,
                            EGL_BLUE_SIZE,
                            8,
                            EGL_DEPTH_SIZE,
                            surface_type != 0 ? 24 : 0,
                            EGL_NONE};
  EGLConfig configs[64];
  EGLint count = 0;
  if (eglChooseConfig(display, attribs, configs, 64, &count) != EGL_TRUE || count == 0) {
    destroy_context(s);
    return fail(ErrorCode::unsupported, where,
                strfmt("no EGL config with OpenGL ES 3 and RGB888 (EGL {}.{}): {}", major, minor,
                       egl_error_name(eglGetError())));
  }
  s.config = configs[0];
  if (visual_id != 0) {
    bool found = false;
    for (EGLint i = 0; i < count && !found; ++i) {
      EGLint id = 0;
      eglGetConfigAttrib(display, configs[i], EGL_NATIVE_VISUAL_ID, &id);
      if (id == visual_id) {
        s.config = configs[i];
        found = true;
      }
    }
    if (!found) {
      destroy_context(s);
      return fail(ErrorCode::unsupported, where,
                  strfmt("no EGL config matches native visual 0x{:x}", visual_id));
    }
  }
  const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  s.context = eglCreateContext(display, s.config, EGL_NO_CONTEXT, ctx_attribs);
  if (s.context == EGL_NO_CONTEXT) {
    const EGLint err = eglGetError();
    destroy_context(s);
    return fail(ErrorCode::unsupported, where,
                strfmt("eglCreateContext (ES 3.0) failed: {}", egl_error_name(err)));
  }
  return s;
}

void query_gl_info(EGLDisplay display, GlInfo& info) {
  auto str = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(s));
  };
  info.vendor = str(GL_VENDOR);
  info.renderer = str(GL_RENDERER);
  info.version = str(GL_VERSION);
  glGetIntegerv(GL_MAX_SAMPLES, &info.max_samples);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &info.max_texture_size);
  const char* egl_ext = eglQueryString(display, EGL_EXTENSIONS);
  info.egl_khr_surfaceless = has_extension(egl_ext, "EGL_KHR_surfaceless_context");
  info.egl_khr_gl_colorspace = has_extension(egl_ext, "EGL_KHR_gl_colorspace");
  info.egl_khr_no_config = has_extension(egl_ext, "EGL_KHR_no_config_context");
  GLint n = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &n);
  for (GLint i = 0; i < n; ++i) {
    const GLubyte* e = glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i));
    if (e != nullptr && std::strcmp(reinterpret_cast<const char*>(e), "GL_EXT_color_buffer_float") == 0) {
      info.gl_ext_color_buffer_float = true;
    }
  }
}

void destroy_context(EglSetup& setup) {
  if (setup.display == EGL_NO_DISPLAY) return;
  eglMakeCurrent(setup.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (setup.context != EGL_NO_CONTEXT) eglDestroyContext(setup.display, setup.context);
  eglTerminate(setup.display);
  setup = EglSetup{};
}

}  // namespace signcom::platform::detail
