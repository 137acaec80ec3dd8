#pragma once
// EGL helpers shared by the EGL backends: client extensions and entry points probed once, config
// and context creation, GL facts. Private to platform/.

#include <string>

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include "signcom/core/error.h"
#include "signcom/platform/display.h"

namespace signcom::platform::detail {

// Client-side (EGL_NO_DISPLAY) extensions and the entry points they provide; null when absent.
struct EglClient {
  bool ext_platform_base = false;
  bool mesa_platform_surfaceless = false;
  bool khr_platform_x11 = false;
  bool khr_platform_gbm = false;
  PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display = nullptr;
  PFNEGLCREATEPLATFORMWINDOWSURFACEEXTPROC create_platform_window_surface = nullptr;
};

// Probed on the first call, then cached.
const EglClient& egl_client();

// "EGL_BAD_ALLOC" etc. for eglGetError().
std::string egl_error_name(EGLint error);

// True when the space-separated `list` holds `name` exactly.
bool has_extension(const char* list, std::string_view name);

// An initialised display with an ES 3 context. `surface_type` is EGL_WINDOW_BIT for windowed
// backends or 0 for surfaceless; `visual_id` (if non-zero) must match the config's native visual.
struct EglSetup {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLConfig config = nullptr;
  EGLContext context = EGL_NO_CONTEXT;
};
Result<EglSetup> create_context(EGLDisplay display, EGLint surface_type, EGLint visual_id, const char* where);

// Fills GL facts (the context must be current).
void query_gl_info(EGLDisplay display, GlInfo& info);

// Tears down what create_context made (safe on a partly made setup).
void destroy_context(EglSetup& setup);

}  // namespace signcom::platform::detail
