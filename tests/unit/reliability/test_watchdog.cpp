// The player's internal watchdog (player/app/src/watchdog.h) in-process: the heartbeat arms it, a
// stall fires it once with the documented line and exit status (an injected exit that records
// instead of ending the process), regular beats and an unarmed watchdog never fire, and the real
// frame loop over the tiny test corpus's pack, presenting into a sink that blocks at one frame, is
// found stuck at that frame.

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include "signcom/app/frame_loop.h"
#include "signcom/app/player.h"
#include "watchdog.h"

namespace signcom::app {
namespace {

using namespace std::chrono_literals;

// What the injected exit saw.
struct Fired {
  std::mutex mutex;
  std::condition_variable cv;
  int calls = 0;
  int status = -1;
  std::string line;
  std::chrono::steady_clock::time_point at;

  FrameWatchdog::StuckFn fn() {
    return [this](const char* l, int s) {
      std::lock_guard<std::mutex> lock(mutex);
      ++calls;
      status = s;
      line = l;
      at = std::chrono::steady_clock::now();
      cv.notify_all();
    };
  }
  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, timeout, [this] { return calls > 0; });
  }
};

TEST(FrameWatchdog, RefusesABadTimeout) {
  EXPECT_FALSE(FrameWatchdog::start(0.0).has_value());
  EXPECT_FALSE(FrameWatchdog::start(-1.0).has_value());
  EXPECT_FALSE(FrameWatchdog::start(std::numeric_limits<double>::quiet_NaN()).has_value());
}

TEST(FrameWatchdog, FiresOnceAfterAStallWithTheLineAndStatus) {
  Fired fired;
  auto w = FrameWatchdog::start(0.5, fired.fn());
  ASSERT_TRUE(w.has_value()) << w.error().to_string();
  for (std::uint64_t f = 0; f < 8; ++f) {
    (*w)->beat(f);
    std::this_thread::sleep_for(10ms);
  }
  const auto stall = std::chrono::steady_clock::now();
  ASSERT_TRUE(fired.wait(3000ms)) << "the watchdog did not fire within 3 s of a stall";
  const double after = std::chrono::duration<double>(fired.at - stall).count();
  EXPECT_GE(after, 0.5 - 0.011);  // one beat period of slack: the last beat came 10 ms before
  EXPECT_LT(after, 3.0);          // 1.25 timeouts nominally; generous for a loaded machine
  EXPECT_EQ(fired.status, kWatchdogExitStatus);
  EXPECT_EQ(fired.line.rfind("signcom-player: watchdog: frame loop stuck for ", 0), 0u) << fired.line;
  EXPECT_NE(fired.line.find(" s at frame 7; exiting"), std::string::npos) << fired.line;
  EXPECT_TRUE((*w)->fired());
  std::this_thread::sleep_for(500ms);
  std::lock_guard<std::mutex> lock(fired.mutex);
  EXPECT_EQ(fired.calls, 1);
}

TEST(FrameWatchdog, RegularBeatsAndNoBeatAtAllNeverFire) {
  Fired beaten, unarmed;
  auto w = FrameWatchdog::start(0.5, beaten.fn());
  auto idle = FrameWatchdog::start(0.5, unarmed.fn());
  ASSERT_TRUE(w.has_value() && idle.has_value());
  const auto end = std::chrono::steady_clock::now() + 1500ms;
  for (std::uint64_t f = 0; std::chrono::steady_clock::now() < end; ++f) {
    (*w)->beat(f);
    std::this_thread::sleep_for(5ms);
  }
  w->reset();  // stops the thread before any stall is long enough
  std::this_thread::sleep_for(700ms);
  EXPECT_FALSE(beaten.wait(0ms));
  EXPECT_FALSE(unarmed.wait(0ms)) << "a watchdog that was never beaten must not fire";
}

// Presents into nothing, except at frame `block_at`, where present() waits until released.
class StallingSink final : public FrameSink {
 public:
  explicit StallingSink(std::uint64_t block_at) : block_at_(block_at) {}
  void present(const FrameOutput& frame) override {
    if (frame.index != block_at_) return;
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return released_; });
  }
  void release() {
    std::lock_guard<std::mutex> lock(mutex_);
    released_ = true;
    cv_.notify_all();
  }

 private:
  std::uint64_t block_at_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool released_ = false;
};

// A session saying two signs over the test corpus's pack (built once by the real dbtool).
Result<Session> watchdog_session() {
  static const std::filesystem::path pack = [] {
    const std::filesystem::path p = std::filesystem::path(SIGNCOM_BINARY_DIR) / "reliability_watchdog.scpk";
    const std::string cmd = std::string("\"") + SIGNCOM_DBTOOL + "\" pack \"" + SIGNCOM_TEST_DATA +
                            "/corpus/corpus.toml\" -o \"" + p.string() + "\" > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return p;
  }();
  PlayerOptions o;
  o.pack = pack.string();
  o.say = "BONJOUR MERCI";
  std::ostringstream log;
  return open_session(o, log);
}

TEST(FrameWatchdog, TheRealFrameLoopStuckInPresentIsFound) {
  auto s = watchdog_session();
  ASSERT_TRUE(s.has_value()) << s.error().to_string();

  Fired fired;
  auto w = FrameWatchdog::start(1.0, fired.fn());
  ASSERT_TRUE(w.has_value());
  StallingSink stalling(12);
  FrameLoopConfig fc;
  fc.fps = 60.0;
  fc.duration = s->duration;
  fc.realtime = true;
  FrameParts parts;
  parts.watchdog = w->get();
  FrameLoop loop(*s->timeline, stalling, s->streamer.get(), fc, parts);
  LoopStats st;
  std::thread frame_thread([&] { st = loop.run(); });
  const bool ok = fired.wait(10000ms);
  stalling.release();
  frame_thread.join();
  ASSERT_TRUE(ok) << "the watchdog did not see the frame loop stuck at frame 12";
  EXPECT_EQ(fired.status, kWatchdogExitStatus);
  EXPECT_NE(fired.line.find(" s at frame 12; exiting"), std::string::npos) << fired.line;
  // Released, the loop ran to its end: the watchdog changed nothing in the loop itself.
  EXPECT_EQ(st.frames, loop.frame_count());
}

// The first present() compiles shaders and uploads the avatar (seconds on a slow board's driver):
// the frame loop arms the watchdog only once it returns, so a long first frame is not a hang; no
// frame after it still is.
TEST(FrameWatchdog, TheFirstPresentIsNotWatched) {
  auto s = watchdog_session();
  ASSERT_TRUE(s.has_value()) << s.error().to_string();
  Fired fired;
  auto w = FrameWatchdog::start(0.3, fired.fn());
  ASSERT_TRUE(w.has_value());
  StallingSink slow_first(0);
  FrameLoopConfig fc;
  fc.fps = 60.0;
  fc.duration = s->duration;
  FrameParts parts;
  parts.watchdog = w->get();
  FrameLoop loop(*s->timeline, slow_first, s->streamer.get(), fc, parts);
  loop.preroll();
  std::thread frame_thread([&] { loop.step(); });  // blocks in present until released below
  std::this_thread::sleep_for(900ms);              // three timeouts
  EXPECT_FALSE(fired.wait(0ms)) << "the watchdog fired during the first present: " << fired.line;
  slow_first.release();
  frame_thread.join();
  // Armed now: no beat after frame 0 is a stuck loop.
  ASSERT_TRUE(fired.wait(5000ms)) << "the watchdog was not armed after the first present";
  EXPECT_NE(fired.line.find(" s at frame 0; exiting"), std::string::npos) << fired.line;
}

}  // namespace
}  // namespace signcom::app
