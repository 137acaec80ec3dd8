#pragma once
// The player's internal watchdog (docs/reliability.md "Watchdog"). The frame thread beats a
// heartbeat once per frame; a watchdog thread checks it a few times per timeout and, when no beat
// came for the timeout, logs "signcom-player: watchdog: frame loop stuck for N s at frame F;
// exiting" and ends the process with kWatchdogExitStatus, so that systemd (Restart=on-failure)
// restarts it. The systemd watchdog (WATCHDOG=1, sent from the frame thread at the start of each frame)
// stops by itself when the frame thread is stuck; this one also covers runs without systemd.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "signcom/core/error.h"

namespace signcom::app {

// The exit status after the watchdog fired: distinct from 1 (an error reported at start) and from
// the signals' 128 + N, so that a unit file or a supervisor can tell a hang from a crash.
inline constexpr int kWatchdogExitStatus = 70;  // EX_SOFTWARE (sysexits.h)

class FrameWatchdog {
 public:
  // Called once, on the watchdog thread, when the frame loop is found stuck: the log line (no
  // newline) and the exit status. The default writes the line to stderr with write(2) and calls
  // _exit(status): the stuck frame thread may hold any lock, so nothing else runs.
  using StuckFn = std::function<void(const char* line, int status)>;

  // Starts the watchdog thread. `timeout_s` > 0. Errors: bad_value for a timeout that is not
  // positive and finite; io when the thread cannot be started.
  static Result<std::unique_ptr<FrameWatchdog>> start(double timeout_s, StuckFn on_stuck = {});

  FrameWatchdog(const FrameWatchdog&) = delete;
  FrameWatchdog& operator=(const FrameWatchdog&) = delete;
  // Stops and joins the watchdog thread; it never fires after this returns.
  ~FrameWatchdog();

  // Frame thread, once per frame: lock-free, never allocates. The first beat arms the watchdog
  // (the time before it, opening the pack and the preroll, is not watched). The frame loop beats
  // just before each present() and arms the watchdog when the first present() has returned (it
  // compiles the shaders and uploads the avatar, which takes seconds on a slow board's driver and
  // minutes under emulation), so that a present() that never returns is seen as a stuck loop.
  void beat(std::uint64_t frame) noexcept;
  // True once the watchdog has fired.
  bool fired() const { return fired_.load(std::memory_order_acquire); }
  double timeout_s() const { return static_cast<double>(timeout_ns_) * 1e-9; }

 private:
  FrameWatchdog(std::int64_t timeout_ns, StuckFn on_stuck);
  void watch();

  const std::int64_t timeout_ns_;
  StuckFn on_stuck_;
  std::atomic<std::int64_t> last_beat_ns_{0};  // 0: not armed yet
  std::atomic<std::uint64_t> frame_{0};
  std::atomic<bool> fired_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;  // guarded by mutex_
  std::thread thread_;
};

}  // namespace signcom::app
