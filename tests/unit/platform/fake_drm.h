#pragma once
// Control and counters of the fake DRM device (fake_drm.cpp, loaded with LD_PRELOAD). Tests find
// these functions with dlsym(RTLD_DEFAULT, ...): absent means the fake is not loaded.

#include <cstddef>
#include <cstdint>

inline constexpr const char* kFakeDrmPath = "/dev/dri/card0";

struct FakeDrmStats {
  std::uint64_t opens = 0;
  std::uint64_t ioctls = 0;
  std::uint64_t unknown_ioctls = 0;
  std::uint64_t errors = 0;  // ioctls refused (EINVAL, ENOENT, EBUSY, ...)
  std::uint64_t busy = 0;    // flips refused because one was in flight (not yet completed)
  std::uint64_t atomic_test_only = 0;
  std::uint64_t atomic_commits = 0;
  std::uint64_t modesets = 0;
  std::uint64_t legacy_setcrtc = 0;
  std::uint64_t legacy_page_flips = 0;
  std::uint64_t flip_events = 0;
  std::uint64_t framebuffers = 0;
};

struct FakeDrmConfig {
  bool no_atomic = false;         // SET_CLIENT_CAP(ATOMIC) fails: the legacy path must be used
  bool refuse_test_only = false;  // every TEST_ONLY commit fails: the backend must fall back
  // 0: a flip completes when it is queued; its event is in the fd at once, stamped at least one
  // 60 Hz period after the one before, with the next sequence number. Above 0: the CRTC has a
  // vblank every `vblank_period_ns` from the modeset (vblank k at modeset + k * period); a flip
  // completes at the first vblank after it was queued, when a thread of the fake writes its event,
  // stamped with that vblank's time and with k as its sequence. Read when a flip is queued.
  std::int64_t vblank_period_ns = 0;
};

// One completed flip, as the device saw it.
struct FakeDrmFlip {
  std::uint32_t fb = 0;           // the framebuffer the flip put on screen
  std::uint32_t sequence = 0;     // drm_event_vblank::sequence of its event
  std::uint64_t user_data = 0;    // drm_event_vblank::user_data of its event (the caller's)
  std::int64_t queued_ns = 0;     // CLOCK_MONOTONIC when the flip was queued
  std::int64_t completed_ns = 0;  // the event's time, in nanoseconds (the event carries microseconds)
};

// The flips completed since the device was opened, in order; those past the array are counted only.
// A flip is logged before its event is written: a reader that has read an event finds its flip here.
struct FakeDrmFlipLog {
  static constexpr std::size_t kCapacity = 512;
  std::uint64_t count = 0;
  FakeDrmFlip flips[kCapacity];
};

extern "C" {
using FakeDrmStatsFn = FakeDrmStats* (*)();
using FakeDrmConfigFn = FakeDrmConfig* (*)();
using FakeDrmFlipLogFn = const FakeDrmFlipLog* (*)();
}
