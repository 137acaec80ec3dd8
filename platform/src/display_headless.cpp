// Headless display: surfaceless EGL (EGL_MESA_platform_surfaceless, or the default display with
// EGL_KHR_surfaceless_context) and an RGBA8 + depth FBO; the clock advances by one period per
// present(), so that offline renders and tests are deterministic.

#include <cmath>
#include "signcom/core/strfmt.h"

#include <GLES3/gl3.h>

#include "display_backends.h"
#include "egl_common.h"

namespace signcom::platform::detail {
namespace {

class HeadlessDisplay final : public Display {
 public:
  ~HeadlessDisplay() override {
    if (egl_.display != EGL_NO_DISPLAY && egl_.context != EGL_NO_CONTEXT) {
      eglMakeCurrent(egl_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_.context);
      glDeleteFramebuffers(1, &fbo_);
      glDeleteRenderbuffers(2, rbo_);
    }
    destroy_context(egl_);
  }

  Result<void> open(const DisplayOptions& options) {
    const char* where = "display headless";
    if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384) {
      return fail(ErrorCode::bad_value, where,
                  strfmt("size {}x{} (expected 1..16384)", options.width, options.height));
    }
    if (!(options.frame_rate > 0.0 && options.frame_rate <= 1000.0)) {
      return fail(ErrorCode::bad_value, where,
                  strfmt("frame rate {} (expected (0, 1000])", options.frame_rate));
    }
    width_ = options.width;
    height_ = options.height;
    period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / options.frame_rate));
    const EglClient& client = egl_client();
    EGLDisplay dpy = EGL_NO_DISPLAY;
    if (client.mesa_platform_surfaceless && client.get_platform_display != nullptr) {
      dpy = client.get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    } else {
      dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    }
    auto setup = create_context(dpy, 0, 0, where);
    if (!setup) return std::unexpected(setup.error());
    egl_ = *setup;
    if (eglMakeCurrent(egl_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_.context) != EGL_TRUE) {
      return fail(
          ErrorCode::unsupported, where,
          strfmt("eglMakeCurrent without a surface failed ({}): EGL_KHR_surfaceless_context is required",
                 egl_error_name(eglGetError())));
    }
    query_gl_info(egl_.display, info_);
    glGenFramebuffers(1, &fbo_);
    glGenRenderbuffers(2, rbo_);
    glBindRenderbuffer(GL_RENDERBUFFER, rbo_[0]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width_, height_);
    glBindRenderbuffer(GL_RENDERBUFFER, rbo_[1]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width_, height_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo_[0]);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rbo_[1]);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      return fail(ErrorCode::unsupported, where,
                  strfmt("the RGBA8 + depth FBO is incomplete (0x{:x})", status));
    }
    glViewport(0, 0, width_, height_);
    return {};
  }

  DisplayKind kind() const override { return DisplayKind::headless; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  unsigned framebuffer() const override { return fbo_; }
  const GlInfo& gl_info() const override { return info_; }

  Result<FrameTiming> present() override {
    glFlush();
    FrameTiming t{.index = index_,
                  .present_ns = static_cast<std::int64_t>(index_) * period_ns_,
                  .frames_behind = 0,
                  .source = StampSource::frame_clock};
    ++index_;
    return t;
  }

 private:
  EglSetup egl_;
  GlInfo info_;
  int width_ = 0;
  int height_ = 0;
  GLuint fbo_ = 0;
  GLuint rbo_[2] = {0, 0};
  std::int64_t period_ns_ = 0;
  std::uint64_t index_ = 0;
};

Result<std::unique_ptr<Display>> open_headless(const DisplayOptions& options) {
  auto d = std::make_unique<HeadlessDisplay>();
  if (auto r = d->open(options); !r) return std::unexpected(r.error());
  return std::unique_ptr<Display>(std::move(d));
}

}  // namespace

const DisplayBackend kHeadlessBackend = {DisplayKind::headless, "headless", &open_headless};

}  // namespace signcom::platform::detail
