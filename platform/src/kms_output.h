#pragma once
// KMS modesetting and page flipping over an open DRM device fd, apart from buffer allocation (GBM
// lives in display_kms.cpp), so that this logic runs against the fake DRM device of the tests
// (tests/unit/platform/fake_drm.cpp), which models the kernel uAPI at the ioctl level.
//
// Atomic first: DRM_CLIENT_CAP_ATOMIC, the primary plane of the chosen CRTC, every commit tried
// with DRM_MODE_ATOMIC_TEST_ONLY before it is made; legacy SETCRTC / PAGE_FLIP when the driver
// has no atomic support or refuses the test. At most one flip in flight: queue_flip() waits for
// the previous flip's event first. Flip times are the event's timestamps (CLOCK_MONOTONIC when the
// driver reports DRM_CAP_TIMESTAMP_MONOTONIC, else CLOCK_MONOTONIC when the event is read).
//
// present() is the display's per-frame step: the modeset for the first frame, a flip for each later
// one, and the FrameTiming of the frame whose flip has completed. With FlipWait::own (what the KMS
// display uses) it waits for the flip it queued: the stamp is this frame's (frames_behind 0) and
// two buffers suffice, one on screen and one drawn. With FlipWait::previous it returns once the
// flip is queued and waits for the previous frame's flip first: the stamp is the previous frame's
// (frames_behind 1), a third buffer is drawn while one flip is in flight. docs/latency.md gives
// what each costs, measured against the fake device on a simulated vblank schedule.

#include <cstdint>
#include <string>

#include "signcom/core/error.h"
#include "signcom/platform/display.h"

namespace signcom::platform::detail {

struct KmsMode {
  int width = 0;
  int height = 0;
  int refresh_hz = 0;
  std::string name;
};

// Which flip KmsOutput::present() waits for before it returns.
enum class FlipWait : std::uint8_t {
  own,       // the flip it queued (frames_behind 0)
  previous,  // the flip queued by the call before (frames_behind 1), one flip left in flight
};

// What one present() did.
struct KmsPresent {
  FrameTiming timing;            // present_ns: the flip time of frame timing.stamped_index()
  std::uint32_t sequence = 0;    // that flip's vblank count (drm_event_vblank::sequence); 0 for the modeset
  std::uint32_t retired_fb = 0;  // the framebuffer that left the screen during this call (0: none)
};

struct KmsStats {
  std::uint64_t flips_queued = 0;
  std::uint64_t flips_completed = 0;
  std::uint64_t test_only_commits = 0;
  std::uint64_t waits_for_previous_flip = 0;  // queue_flip() found a flip still in flight
};

class KmsOutput {
 public:
  KmsOutput() = default;
  ~KmsOutput();
  KmsOutput(KmsOutput&& other) noexcept;
  KmsOutput& operator=(KmsOutput&& other) noexcept;
  KmsOutput(const KmsOutput&) = delete;
  KmsOutput& operator=(const KmsOutput&) = delete;

  // Chooses the first connected connector, its preferred mode (or the first), an encoder and CRTC
  // that can drive it and, with atomic, the CRTC's primary plane. `force_legacy` skips atomic.
  // The fd stays owned by the caller. ErrorCode::not_found names what is missing (no connected
  // connector, no CRTC, no primary plane), io names the ioctl that failed and errno.
  static Result<KmsOutput> open(int fd, bool force_legacy = false);

  // DRM framebuffer for a buffer object (ADDFB2): GEM `handle`, `stride` bytes per row, DRM fourcc.
  Result<std::uint32_t> add_framebuffer(std::uint32_t handle, int width, int height, std::uint32_t stride,
                                        std::uint32_t fourcc);
  void remove_framebuffer(std::uint32_t fb);

  // Shows `fb` with the chosen mode (blocking modeset): the first frame.
  Result<void> modeset(std::uint32_t fb);
  // Queues a flip to `fb` for the next vblank, with an event; waits for the previous one first.
  Result<void> queue_flip(std::uint32_t fb);
  // Waits (up to `timeout_ms`) for the flip in flight and returns its time (ns). ErrorCode::io on
  // timeout or a read error; returns the last flip time when none is in flight.
  Result<std::int64_t> wait_for_flip(int timeout_ms = 1000);

  // Shows `fb` as the next frame (index: the count of earlier successful calls) and returns the
  // timing of the frame whose flip completed last, as `wait` says. `retired_fb`'s buffer may be
  // drawn into again; `fb` must not be until it is retired. On an error the frame is not counted;
  // flip_pending() then says whether `fb` was queued all the same.
  Result<KmsPresent> present(std::uint32_t fb, FlipWait wait);

  bool flip_pending() const { return pending_; }
  bool atomic() const { return atomic_; }
  const KmsMode& mode() const { return mode_; }
  const KmsStats& stats() const { return stats_; }
  std::uint32_t crtc_id() const { return crtc_id_; }
  std::uint32_t connector_id() const { return connector_id_; }
  std::uint32_t plane_id() const { return plane_id_; }

 private:
  struct Props {
    std::uint32_t conn_crtc_id = 0;
    std::uint32_t crtc_mode_id = 0;
    std::uint32_t crtc_active = 0;
    std::uint32_t plane_fb_id = 0;
    std::uint32_t plane_crtc_id = 0;
    std::uint32_t plane_src[4] = {};   // SRC_X, SRC_Y, SRC_W, SRC_H
    std::uint32_t plane_crtc[4] = {};  // CRTC_X, CRTC_Y, CRTC_W, CRTC_H
  };
  Result<void> find_atomic_props();
  Result<void> atomic_commit(std::uint32_t fb, bool modeset, bool test_only, bool event);
  void release();
  static void on_flip(int fd, unsigned sequence, unsigned sec, unsigned usec, void* data);

  // A frame handed to present(): queued (in flight) or on screen.
  struct Shown {
    std::uint32_t fb = 0;
    std::uint64_t index = 0;
    std::int64_t flip_ns = 0;    // when it reached the screen (on screen only)
    std::uint32_t sequence = 0;  // the vblank count of that flip (on screen only)
  };

  int fd_ = -1;
  bool atomic_ = false;
  bool monotonic_timestamps_ = false;
  bool pending_ = false;
  std::uint32_t connector_id_ = 0;
  std::uint32_t crtc_id_ = 0;
  std::uint32_t plane_id_ = 0;
  std::uint32_t mode_blob_ = 0;
  unsigned char mode_info_[68] = {};  // drmModeModeInfo, kept opaque here
  KmsMode mode_;
  Props props_;
  KmsStats stats_;
  std::int64_t last_flip_ns_ = 0;
  std::uint64_t frames_ = 0;      // successful present() calls
  Shown in_flight_;               // the frame whose flip is queued (valid while pending_)
  Shown on_screen_;               // the frame whose flip completed last
  std::uint32_t retired_fb_ = 0;  // set by on_flip: the framebuffer that left the screen
};

}  // namespace signcom::platform::detail
