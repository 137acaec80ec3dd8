#pragma once
// Display backends: an OpenGL ES 3 context current on the calling thread and a framebuffer to draw
// into, presented once per frame. One file per backend (src/display_*.cpp, chosen in CMake); the
// registry (src/display_registry.cpp) is the only place that knows which were built.
//
//   headless  surfaceless EGL (EGL_MESA_platform_surfaceless) + an FBO; deterministic frame clock
//   x11       EGL window surface on an X11 window (development)
//   kms       GBM buffers scanned out with DRM/KMS (atomic with TEST_ONLY, legacy fallback)
//   none      no display at all (motion only): open_display fails with ErrorCode::unsupported

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "signcom/core/error.h"

namespace signcom::platform {

enum class DisplayKind : std::uint8_t { none, headless, x11, kms };

std::string_view to_string(DisplayKind kind);
// Parses "none", "headless", "x11" or "kms" (ErrorCode::bad_value names the accepted values).
Result<DisplayKind> parse_display_kind(std::string_view text);

struct DisplayOptions {
  int width = 320;
  int height = 240;
  double frame_rate = 60.0;              // the headless clock's rate; ignored where the display paces frames
  std::string title = "SignCom Player";  // x11 window title
  std::string drm_device = "/dev/dri/card0";  // kms
};

// EGL and GL extension facts probed once when the display is opened.
struct GlInfo {
  std::string vendor;
  std::string renderer;
  std::string version;
  int max_samples = 0;  // GL_MAX_SAMPLES (0: no multisampling)
  int max_texture_size = 0;
  bool egl_khr_surfaceless = false;
  bool egl_khr_gl_colorspace = false;
  bool egl_khr_no_config = false;
  bool gl_ext_color_buffer_float = false;
};

// What a FrameTiming's `present_ns` is.
enum class StampSource : std::uint8_t {
  frame_clock,  // index * period of a deterministic clock, not CLOCK_MONOTONIC (headless)
  swap,         // CLOCK_MONOTONIC at the return from eglSwapBuffers (x11)
  page_flip,    // CLOCK_MONOTONIC of the page flip (kms: the kernel's event, or the modeset's return)
};

// When a presented frame reached the screen. `index` counts present() calls from 0. The stamp
// `present_ns` belongs to the frame presented `frames_behind` calls before this one (0: this frame,
// 1: the frame before; stamped_index() names it), so that a caller never infers it from the kind of
// display. `present_ns` is CLOCK_MONOTONIC nanoseconds of that frame's page flip (kms: the
// kernel's page-flip event, or the return of the modeset for the first frame), of the return from
// eglSwapBuffers (x11), or index * period of the deterministic clock (headless, starting at 0).
struct FrameTiming {
  std::uint64_t index = 0;
  std::int64_t present_ns = 0;
  int frames_behind = 0;  // 0 or 1, and never more than `index`
  StampSource source = StampSource::frame_clock;

  // The index of the frame whose flip or swap `present_ns` is.
  std::uint64_t stamped_index() const { return index - static_cast<std::uint64_t>(frames_behind); }
};

class Display {
 public:
  virtual ~Display() = default;
  Display() = default;
  Display(const Display&) = delete;
  Display& operator=(const Display&) = delete;

  virtual DisplayKind kind() const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // The GL framebuffer object that the frame must end up in (0 for a window surface). The context is
  // current on the thread that opened the display.
  virtual unsigned framebuffer() const = 0;
  virtual const GlInfo& gl_info() const = 0;
  // Shows the frame drawn into framebuffer() and returns its timing. kms queues this frame's flip
  // and waits for it (one flip in flight at most, frames_behind 0); x11 returns after the swap;
  // headless only advances its clock.
  virtual Result<FrameTiming> present() = 0;
};

// Opens a display of `kind`. ErrorCode::unsupported when the backend was not built or is `none`,
// io when the device, server or EGL refuses (the message names the call and the EGL error).
Result<std::unique_ptr<Display>> open_display(DisplayKind kind, const DisplayOptions& options);

// The backends this build contains, in the registry's order.
std::span<const DisplayKind> built_displays();

}  // namespace signcom::platform
