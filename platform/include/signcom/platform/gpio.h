#pragma once
// GPIO lines for latency measurement: a marker output line (pulsed at gloss receipt, for a scope or a
// logic analyser) and a photodiode input line read with both-edge events carrying the kernel's
// timestamps. One file per backend, chosen in CMake:
//
//   gpiod  libgpiod 1.6 over the GPIO character device (uAPI v1), src/gpio_gpiod.cpp
//   none   no GPIO: open_gpio fails with ErrorCode::unsupported, src/gpio_none.cpp
//
// Every timestamp is CLOCK_MONOTONIC nanoseconds (platform/clock.h). Linux 5.7 and later stamp v1
// line events on CLOCK_MONOTONIC; older kernels used CLOCK_REALTIME. The backend tells them apart on
// the first event (a stamp more than a day ahead of the monotonic clock is on the realtime clock) and
// converts realtime stamps, counting them in GpioStats::realtime_stamps.

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "signcom/core/error.h"

namespace signcom::platform {

// The kernel's line event FIFO holds this many events (DECLARE_KFIFO(..., 16) in gpiolib-cdev.c);
// an event arriving while it is full is dropped by the kernel.
inline constexpr std::size_t kGpioKernelEventFifo = 16;

enum class GpioEdge : std::uint8_t { rising, falling };

struct GpioEdgeEvent {
  std::int64_t timestamp_ns = 0;  // CLOCK_MONOTONIC, from the kernel's event stamp
  GpioEdge edge = GpioEdge::rising;
};

struct GpioConfig {
  // A chip name ("gpiochip0"), path ("/dev/gpiochip0"), label ("pinctrl-bcm2835") or number ("0"),
  // as gpiod_chip_open_lookup accepts.
  std::string chip = "gpiochip0";
  int marker_line = -1;      // output line offset pulsed at gloss receipt; -1: none
  int photodiode_line = -1;  // input line offset with both-edge events; -1: none
  // The photodiode circuit drives the line low when lit (a transistor or an inverting comparator):
  // the line is requested active-low so that "rising" still means "the screen turned bright".
  bool photodiode_active_low = false;
  std::string consumer = "signcom-player";
};

struct GpioStats {
  std::uint64_t events = 0;           // edge events read
  std::uint64_t full_reads = 0;       // drains that found kGpioKernelEventFifo or more events queued
  std::uint64_t repeated_edges = 0;   // two rising (or two falling) edges in a row: events were lost
  std::uint64_t realtime_stamps = 0;  // events stamped on CLOCK_REALTIME (kernel < 5.7), converted
  std::uint64_t marker_pulses = 0;    // set_marker(true) calls
};

class Gpio {
 public:
  virtual ~Gpio() = default;
  Gpio() = default;
  Gpio(const Gpio&) = delete;
  Gpio& operator=(const Gpio&) = delete;

  // Drives the marker output line (ErrorCode::unsupported without a marker line).
  virtual Result<void> set_marker(bool high) = 0;
  // Reads the photodiode line's current value (ErrorCode::unsupported without one).
  virtual Result<bool> photodiode_value() = 0;
  // The file descriptor that becomes readable when edge events are queued (for the caller's poll),
  // or -1 without a photodiode line.
  virtual int event_fd() const = 0;
  // Reads every queued edge event, oldest first, into `out` without blocking, until the kernel's FIFO
  // is empty or `out` is full; returns how many were written. Waits up to `timeout_ms` (0: none,
  // -1: forever) for the first event. Allocation-free: the caller owns `out`.
  virtual Result<std::size_t> read_events(std::span<GpioEdgeEvent> out, int timeout_ms) = 0;
  virtual GpioStats stats() const = 0;
};

// Opens the configured lines on the built backend (ErrorCode::unsupported where none was built,
// ErrorCode::io or not_found where the chip or a line cannot be had).
Result<std::unique_ptr<Gpio>> open_gpio(const GpioConfig& config);

// Whether a GPIO backend was built ("gpiod") or not ("none").
std::string_view gpio_backend_name();

}  // namespace signcom::platform
