#pragma once
// Control and counters of the fake gpiochip (fake_gpiochip.cpp, loaded with LD_PRELOAD). Tests find
// these functions with dlsym(RTLD_DEFAULT, ...): absent means the fake is not loaded.
//
// The fake models the GPIO character device uAPI v1 (linux/gpio.h) that libgpiod 1.6 uses, so that
// the tests check OUR USE of that uAPI through an unmodified libgpiod, not a kernel.

#include <cstdint>

inline constexpr const char* kFakeGpiochipPath = "/dev/gpiochip0";
inline constexpr const char* kFakeGpiochipLabel = "fake-bcm2835";
inline constexpr unsigned kFakeGpiochipLines = 54;  // as the BCM2835 family's pinctrl chip
// By default the marker output GPIO17 (header pin 11) is wired to the photodiode input GPIO27
// (header pin 13): a pulse out is an edge in.
inline constexpr unsigned kFakeWireOut = 17;
inline constexpr unsigned kFakeWireIn = 27;

struct FakeGpiochipStats {
  std::uint64_t opens = 0;
  std::uint64_t ioctls = 0;
  std::uint64_t unknown_ioctls = 0;
  std::uint64_t errors = 0;  // ioctls or reads refused (EINVAL, EBUSY, EPERM, EAGAIN)
  std::uint64_t handle_requests = 0;
  std::uint64_t event_requests = 0;
  std::uint64_t events_queued = 0;
  std::uint64_t events_dropped = 0;  // the 16-event FIFO was full, as the kernel drops them
  std::uint64_t reads = 0;
  std::uint64_t events_read = 0;
};

struct FakeGpiochipConfig {
  int wire_out = static_cast<int>(kFakeWireOut);  // -1: no wire
  int wire_in = static_cast<int>(kFakeWireIn);
  bool realtime_stamps = false;  // stamp events on CLOCK_REALTIME, as kernels before 5.7 did
};

extern "C" {
using FakeGpiochipStatsFn = FakeGpiochipStats* (*)();
using FakeGpiochipConfigFn = FakeGpiochipConfig* (*)();
// Drives an input line's physical level at `timestamp_ns` (0: now, on the configured clock), as a
// photodiode circuit would; edge events are queued for a line requested with matching edge flags.
using FakeGpiochipDriveFn = int (*)(unsigned line, int level, std::uint64_t timestamp_ns);
// Out of process: FAKE_GPIOCHIP_CONTROL=FIFO makes the fake read "LINE LEVEL TIMESTAMP_NS" lines
// from that FIFO and drive the lines so (TIMESTAMP_NS on the configured clock, 0: now).
// Number of events waiting in the FIFO of the event request on `line` (-1: none requested).
using FakeGpiochipPendingFn = int (*)(unsigned line);
}
