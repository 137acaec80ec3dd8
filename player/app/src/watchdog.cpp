#include "watchdog.h"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <system_error>

#include "signcom/platform/clock.h"

namespace signcom::app {
namespace {

using platform::monotonic_ns;  // the project's one time base (platform/clock.h)

void log_and_exit(const char* line, int status) {
  char buf[256];
  const int n = std::snprintf(buf, sizeof buf, "%s\n", line);
  if (n > 0) {
    const ssize_t ignored =
        ::write(STDERR_FILENO, buf, std::min(static_cast<std::size_t>(n), sizeof buf - 1));
    (void)ignored;
  }
  ::_exit(status);
}

}  // namespace

Result<std::unique_ptr<FrameWatchdog>> FrameWatchdog::start(double timeout_s, StuckFn on_stuck) {
  if (!std::isfinite(timeout_s) || timeout_s <= 0.0 || timeout_s > 1e6)
    return fail(ErrorCode::bad_value, "--watchdog-timeout",
                "found " + std::to_string(timeout_s) + " s, expected a positive number of seconds");
  const auto ns = static_cast<std::int64_t>(std::llround(timeout_s * 1e9));
  std::unique_ptr<FrameWatchdog> w(new (std::nothrow) FrameWatchdog(ns, std::move(on_stuck)));
  if (!w) return fail(ErrorCode::io, "watchdog", "out of memory");
  try {
    w->thread_ = std::thread([p = w.get()] { p->watch(); });
  } catch (const std::system_error& e) {
    return fail(ErrorCode::io, "watchdog", std::string("cannot start the watchdog thread: ") + e.what());
  }
  return w;
}

FrameWatchdog::FrameWatchdog(std::int64_t timeout_ns, StuckFn on_stuck)
    : timeout_ns_(timeout_ns), on_stuck_(on_stuck ? std::move(on_stuck) : StuckFn(log_and_exit)) {}

FrameWatchdog::~FrameWatchdog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void FrameWatchdog::beat(std::uint64_t frame) noexcept {
  frame_.store(frame, std::memory_order_relaxed);
  last_beat_ns_.store(monotonic_ns(), std::memory_order_release);
}

void FrameWatchdog::watch() {
  // A few checks per timeout: the watchdog fires between 1 and 1.25 timeouts after the last beat.
  const auto period = std::chrono::nanoseconds(std::clamp<std::int64_t>(timeout_ns_ / 4, 1000000, 250000000));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, period, [this] { return stop_; });
    if (stop_) return;
    const std::int64_t last = last_beat_ns_.load(std::memory_order_acquire);
    if (last == 0) continue;
    const std::int64_t stuck = monotonic_ns() - last;
    if (stuck < timeout_ns_) continue;
    char line[160];
    std::snprintf(line, sizeof line,
                  "signcom-player: watchdog: frame loop stuck for %.1f s at frame %llu; exiting",
                  static_cast<double>(stuck) * 1e-9,
                  static_cast<unsigned long long>(frame_.load(std::memory_order_relaxed)));
    fired_.store(true, std::memory_order_release);
    lock.unlock();
    on_stuck_(line, kWatchdogExitStatus);
    return;
  }
}

}  // namespace signcom::app
