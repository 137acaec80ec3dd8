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

#include <cstdint>
#include <string>

#include "signcom/core/error.h"

namespace signcom::platform::detail {

struct KmsMode {
  int width = 0;
  int height = 0;
  int refresh_hz = 0;
  std::string name;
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
};

}  // namespace signcom::platform::detail
