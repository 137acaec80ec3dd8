// X11 display: an EGL window surface on a plain X11 window (development). The frame is drawn into
// the default framebuffer (0); present() swaps and stamps CLOCK_MONOTONIC after the swap returns.

#include "signcom/core/strfmt.h"

#include <GLES3/gl3.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>

#include "display_backends.h"
#include "egl_common.h"
#include "signcom/platform/clock.h"

namespace signcom::platform::detail {
namespace {

class X11Display final : public Display {
 public:
  ~X11Display() override {
    if (egl_.display != EGL_NO_DISPLAY) {
      eglMakeCurrent(egl_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (surface_ != EGL_NO_SURFACE) eglDestroySurface(egl_.display, surface_);
    }
    destroy_context(egl_);
    if (x_ != nullptr) {
      if (window_ != 0) XDestroyWindow(x_, window_);
      XCloseDisplay(x_);
    }
  }

  Result<void> open(const DisplayOptions& options) {
    const char* where = "display x11";
    if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384) {
      return fail(ErrorCode::bad_value, where,
                  strfmt("size {}x{} (expected 1..16384)", options.width, options.height));
    }
    width_ = options.width;
    height_ = options.height;
    x_ = XOpenDisplay(nullptr);
    if (x_ == nullptr)
      return fail(ErrorCode::io, where, "XOpenDisplay failed (is DISPLAY set and the server running?)");
    const EglClient& client = egl_client();
    EGLDisplay dpy = client.khr_platform_x11 && client.get_platform_display != nullptr
                         ? client.get_platform_display(EGL_PLATFORM_X11_KHR, x_, nullptr)
                         : eglGetDisplay(reinterpret_cast<EGLNativeDisplayType>(x_));
    auto setup = create_context(dpy, EGL_WINDOW_BIT, 0, where);
    if (!setup) return std::unexpected(setup.error());
    egl_ = *setup;
    EGLint visual_id = 0;
    eglGetConfigAttrib(egl_.display, egl_.config, EGL_NATIVE_VISUAL_ID, &visual_id);
    XVisualInfo templ{};
    templ.visualid = static_cast<VisualID>(visual_id);
    int count = 0;
    XVisualInfo* vi = XGetVisualInfo(x_, VisualIDMask, &templ, &count);
    if (vi == nullptr || count == 0)
      return fail(ErrorCode::unsupported, where, strfmt("no X visual 0x{:x}", visual_id));
    const Window root = RootWindow(x_, vi->screen);
    XSetWindowAttributes attrs{};
    attrs.colormap = XCreateColormap(x_, root, vi->visual, AllocNone);
    attrs.event_mask = StructureNotifyMask | ExposureMask;
    window_ = XCreateWindow(x_, root, 0, 0, static_cast<unsigned>(width_), static_cast<unsigned>(height_), 0,
                            vi->depth, InputOutput, vi->visual, CWColormap | CWEventMask, &attrs);
    XFree(vi);
    XStoreName(x_, window_, options.title.c_str());
    XMapWindow(x_, window_);
    XSync(x_, False);
    surface_ =
        eglCreateWindowSurface(egl_.display, egl_.config, static_cast<EGLNativeWindowType>(window_), nullptr);
    if (surface_ == EGL_NO_SURFACE) {
      return fail(ErrorCode::io, where,
                  strfmt("eglCreateWindowSurface failed: {}", egl_error_name(eglGetError())));
    }
    if (eglMakeCurrent(egl_.display, surface_, surface_, egl_.context) != EGL_TRUE) {
      return fail(ErrorCode::io, where, strfmt("eglMakeCurrent failed: {}", egl_error_name(eglGetError())));
    }
    eglSwapInterval(egl_.display, 1);
    query_gl_info(egl_.display, info_);
    glViewport(0, 0, width_, height_);
    return {};
  }

  DisplayKind kind() const override { return DisplayKind::x11; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  unsigned framebuffer() const override { return 0; }
  const GlInfo& gl_info() const override { return info_; }

  Result<FrameTiming> present() override {
    while (XPending(x_) > 0) {
      XEvent e;
      XNextEvent(x_, &e);
    }
    if (eglSwapBuffers(egl_.display, surface_) != EGL_TRUE) {
      return fail(ErrorCode::io, "display x11",
                  strfmt("eglSwapBuffers failed: {}", egl_error_name(eglGetError())));
    }
    // The swap of this frame has returned: the stamp is this frame's.
    return FrameTiming{
        .index = index_++, .present_ns = monotonic_ns(), .frames_behind = 0, .source = StampSource::swap};
  }

 private:
  ::Display* x_ = nullptr;
  Window window_ = 0;
  EglSetup egl_;
  EGLSurface surface_ = EGL_NO_SURFACE;
  GlInfo info_;
  int width_ = 0;
  int height_ = 0;
  std::uint64_t index_ = 0;
};

Result<std::unique_ptr<Display>> open_x11(const DisplayOptions& options) {
  auto d = std::make_unique<X11Display>();
  if (auto r = d->open(options); !r) return std::unexpected(r.error());
  return std::unique_ptr<Display>(std::move(d));
}

}  // namespace

const DisplayBackend kX11Backend = {DisplayKind::x11, "x11", &open_x11};

}  // namespace signcom::platform::detail
