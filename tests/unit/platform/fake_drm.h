#pragma once
// Control and counters of the fake DRM device (fake_drm.cpp, loaded with LD_PRELOAD). Tests find
// these functions with dlsym(RTLD_DEFAULT, ...): absent means the fake is not loaded.

#include <cstdint>

inline constexpr const char* kFakeDrmPath = "/dev/dri/card0";

struct FakeDrmStats {
  std::uint64_t opens = 0;
  std::uint64_t ioctls = 0;
  std::uint64_t unknown_ioctls = 0;
  std::uint64_t errors = 0;           // ioctls refused (EINVAL, ENOENT, EBUSY, ...)
  std::uint64_t busy = 0;             // flips refused because one was in flight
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
};

extern "C" {
using FakeDrmStatsFn = FakeDrmStats* (*)();
using FakeDrmConfigFn = FakeDrmConfig* (*)();
}
