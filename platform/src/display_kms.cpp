// KMS display: GBM scan-out buffers rendered by EGL (EGL_PLATFORM_GBM_KHR), shown with KmsOutput
// (atomic with TEST_ONLY, legacy fallback, page-flip events, at most one flip in flight). Each
// present() hands the frame's buffer to KmsOutput::present with FlipWait::own: the first frame is
// the modeset, each later one queues its flip and waits for the flip's event, so that
// FrameTiming::present_ns is this frame's flip time (frames_behind 0); the buffer that left the
// screen is then released to GBM. The buffers locked here are the one on screen and, during a
// call, the one being shown (docs/latency.md says why the flip is not left in flight).

#include <array>
#include <cassert>
#include <cerrno>
#include <cstring>

#include <GLES3/gl3.h>
#include <fcntl.h>
#include <gbm.h>
#include <unistd.h>

#include "display_backends.h"
#include "egl_common.h"
#include "kms_output.h"
#include "signcom/core/strfmt.h"
#include "signcom/platform/clock.h"

namespace signcom::platform::detail {
namespace {

class KmsDisplay final : public Display {
 public:
  ~KmsDisplay() override {
    if (output_.flip_pending()) (void)output_.wait_for_flip(200);
    if (egl_.display != EGL_NO_DISPLAY) {
      eglMakeCurrent(egl_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (surface_ != EGL_NO_SURFACE) eglDestroySurface(egl_.display, surface_);
    }
    destroy_context(egl_);
    if (gbm_surface_ != nullptr) {
      for (Locked& l : locked_)
        if (l.bo != nullptr) gbm_surface_release_buffer(gbm_surface_, l.bo);
      gbm_surface_destroy(gbm_surface_);
    }
    if (gbm_ != nullptr) gbm_device_destroy(gbm_);
    output_ = KmsOutput{};
    if (fd_ >= 0) close(fd_);
  }

  Result<void> open(const DisplayOptions& options) {
    const std::string where = "display kms " + options.drm_device;
    fd_ = ::open(options.drm_device.c_str(), O_RDWR | O_CLOEXEC);
    if (fd_ < 0) return fail(ErrorCode::io, where, strfmt("open failed: {}", std::strerror(errno)));
    auto out = KmsOutput::open(fd_);
    if (!out) return std::unexpected(out.error());
    output_ = std::move(*out);
    width_ = output_.mode().width;
    height_ = output_.mode().height;
    gbm_ = gbm_create_device(fd_);
    if (gbm_ == nullptr)
      return fail(ErrorCode::unsupported, where, "gbm_create_device failed (no GBM driver for this device)");
    gbm_surface_ =
        gbm_surface_create(gbm_, static_cast<std::uint32_t>(width_), static_cast<std::uint32_t>(height_),
                           GBM_FORMAT_XRGB8888, GBM_BO_USE_SCANOUT | GBM_BO_USE_RENDERING);
    if (gbm_surface_ == nullptr)
      return fail(ErrorCode::unsupported, where, "gbm_surface_create (XRGB8888, scanout) failed");
    const EglClient& client = egl_client();
    EGLDisplay dpy = client.khr_platform_gbm && client.get_platform_display != nullptr
                         ? client.get_platform_display(EGL_PLATFORM_GBM_KHR, gbm_, nullptr)
                         : eglGetDisplay(reinterpret_cast<EGLNativeDisplayType>(gbm_));
    auto setup = create_context(dpy, EGL_WINDOW_BIT, GBM_FORMAT_XRGB8888, where.c_str());
    if (!setup) return std::unexpected(setup.error());
    egl_ = *setup;
    surface_ = eglCreateWindowSurface(egl_.display, egl_.config,
                                      reinterpret_cast<EGLNativeWindowType>(gbm_surface_), nullptr);
    if (surface_ == EGL_NO_SURFACE) {
      return fail(ErrorCode::io, where,
                  strfmt("eglCreateWindowSurface failed: {}", egl_error_name(eglGetError())));
    }
    if (eglMakeCurrent(egl_.display, surface_, surface_, egl_.context) != EGL_TRUE) {
      return fail(ErrorCode::io, where, strfmt("eglMakeCurrent failed: {}", egl_error_name(eglGetError())));
    }
    query_gl_info(egl_.display, info_);
    glViewport(0, 0, width_, height_);
    return {};
  }

  DisplayKind kind() const override { return DisplayKind::kms; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  unsigned framebuffer() const override { return 0; }
  const GlInfo& gl_info() const override { return info_; }

  Result<FrameTiming> present() override {
    if (eglSwapBuffers(egl_.display, surface_) != EGL_TRUE) {
      return fail(ErrorCode::io, "display kms",
                  strfmt("eglSwapBuffers failed: {}", egl_error_name(eglGetError())));
    }
    gbm_bo* bo = gbm_surface_lock_front_buffer(gbm_surface_);
    if (bo == nullptr) return fail(ErrorCode::io, "display kms", "gbm_surface_lock_front_buffer failed");
    auto fb = framebuffer_of(bo);
    if (!fb) {
      gbm_surface_release_buffer(gbm_surface_, bo);
      return std::unexpected(fb.error());
    }
    auto shown = output_.present(*fb, kFlipWait);
    if (!shown) {
      // A buffer whose flip was queued all the same stays locked until it has left the screen.
      if (output_.flip_pending()) {
        keep_locked(bo, *fb);
      } else {
        gbm_surface_release_buffer(gbm_surface_, bo);
      }
      return std::unexpected(shown.error());
    }
    keep_locked(bo, *fb);
    if (shown->retired_fb != 0) release_locked(shown->retired_fb);
    return shown->timing;
  }

 private:
  // The DRM framebuffer of a GBM buffer, made once and kept as the buffer's user data.
  Result<std::uint32_t> framebuffer_of(gbm_bo* bo) {
    if (void* data = gbm_bo_get_user_data(bo); data != nullptr) {
      return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(data));
    }
    auto fb = output_.add_framebuffer(gbm_bo_get_handle(bo).u32, static_cast<int>(gbm_bo_get_width(bo)),
                                      static_cast<int>(gbm_bo_get_height(bo)), gbm_bo_get_stride(bo),
                                      gbm_bo_get_format(bo));
    if (!fb) return fb;
    gbm_bo_set_user_data(bo, reinterpret_cast<void*>(static_cast<std::uintptr_t>(*fb)), nullptr);
    return fb;
  }

  // A buffer locked from the GBM surface: on screen, or queued for a flip.
  struct Locked {
    gbm_bo* bo = nullptr;
    std::uint32_t fb = 0;
  };

  void keep_locked(gbm_bo* bo, std::uint32_t fb) {
    for (Locked& l : locked_) {
      if (l.bo == bo) return;
      if (l.bo == nullptr) {
        l = Locked{bo, fb};
        return;
      }
    }
    assert(false && "more buffers locked than one on screen, one in flight and one drawn");
  }

  void release_locked(std::uint32_t fb) {
    for (Locked& l : locked_) {
      if (l.bo != nullptr && l.fb == fb) {
        gbm_surface_release_buffer(gbm_surface_, l.bo);
        l = Locked{};
      }
    }
  }

  // This frame's flip is waited for: see the file comment and docs/latency.md.
  static constexpr FlipWait kFlipWait = FlipWait::own;

  int fd_ = -1;
  KmsOutput output_;
  gbm_device* gbm_ = nullptr;
  gbm_surface* gbm_surface_ = nullptr;
  std::array<Locked, 3> locked_{};
  EglSetup egl_;
  EGLSurface surface_ = EGL_NO_SURFACE;
  GlInfo info_;
  int width_ = 0;
  int height_ = 0;
};

Result<std::unique_ptr<Display>> open_kms(const DisplayOptions& options) {
  auto d = std::make_unique<KmsDisplay>();
  if (auto r = d->open(options); !r) return std::unexpected(r.error());
  return std::unique_ptr<Display>(std::move(d));
}

}  // namespace

const DisplayBackend kKmsBackend = {DisplayKind::kms, "kms", &open_kms};

}  // namespace signcom::platform::detail
