// The socket's prefetch of accepted plans (director.h, Prefetch outputs): an utterance
// queued behind another is prefetched when accepted, so that its first frames find their fragments
// decoded. On the simulated clock (FrameLoop without --realtime: after each frame the loop waits for
// the streamer to handle that frame's requests, its share of a real frame period) the queued
// utterance's first frames have no stream underrun; with the prefetch turned off they have some (the
// timeline's own look-ahead asks for them only in the frame that samples them).

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "../../../player/app/src/socket_session.h"
#include "../plan/plan_test_util.h"
#include "signcom/app/frame_loop.h"
#include "signcom/app/player.h"
#include "signcom/platform/clock.h"

namespace signcom::app {
namespace {

constexpr double kFps = 60.0;
// Frames of the queued utterance checked from its handover on.
constexpr int kFirstFrames = 12;

ipc::Incoming say_one(const std::string& gloss) {
  ipc::SayRequest r;
  ipc::SayItem item;
  item.gloss = gloss;
  r.glosses.push_back(item);
  r.priority = ipc::Priority::queue;
  ipc::Incoming in;
  in.command.emplace(ipc::SayCommand{std::move(r)});
  return in;
}

std::int64_t clock_ns() {
  return platform::monotonic_ns();
}

// Runs: MOI said, then AMI queued behind it a few frames later; returns the stream underruns of
// AMI's first kFirstFrames frames (from the frame that takes it over).
std::uint64_t queued_first_frame_underruns(bool prefetch) {
  const auto pack = test::sample_pack_path();
  PlayerOptions o;
  o.pack = pack.string();
  o.socket = "unused";
  std::ostringstream log;
  auto s = open_session(o, log);
  EXPECT_TRUE(s.has_value()) << (s ? "" : s.error().to_string());
  if (!s) return 0;
  NullSink sink;
  FrameLoopConfig fc;
  fc.fps = kFps;
  fc.duration = 30.0;
  fc.realtime = false;
  director::DirectorConfig dc;
  dc.fps = kFps;
  dc.clock = &clock_ns;
  dc.prefetch_accepted = prefetch;
  director::Director director(*s->planner, dc);
  FrameParts parts;
  parts.director = &director;
  FrameLoop loop(*s->timeline, sink, s->streamer.get(), fc, parts);
  loop.preroll();

  loop.handle_request(say_one("MOI"));
  for (int i = 0; i < 5; ++i) loop.step();
  EXPECT_EQ(loop.stats().commands, 1u);
  loop.handle_request(say_one("AMI"));
  EXPECT_TRUE(director.busy());
  // Frames until AMI takes over (MOI's last sign has ended), then its first frames.
  std::uint64_t underruns = 0;
  int counted = 0;
  for (int frame = 0; frame < 60 * 20 && counted < kFirstFrames; ++frame) {
    const std::uint64_t before = s->streamer->stats().underruns;
    if (!loop.step()) break;
    if (loop.stats().commands >= 2) {
      underruns += s->streamer->stats().underruns - before;
      ++counted;
    }
  }
  EXPECT_EQ(counted, kFirstFrames) << "the queued utterance never took over";
  return underruns;
}

TEST(SocketPrefetch, QueuedUtteranceFirstFramesDoNotUnderrun) {
  if (test::sample_pack_path().empty()) GTEST_SKIP() << "assets/corpus or signcom-dbtool missing";
  EXPECT_EQ(queued_first_frame_underruns(true), 0u);
}

// The check above is meaningful: without the prefetch the same frames underrun.
TEST(SocketPrefetch, WithoutThePrefetchTheyUnderrun) {
  if (test::sample_pack_path().empty()) GTEST_SKIP() << "assets/corpus or signcom-dbtool missing";
  EXPECT_GT(queued_first_frame_underruns(false), 0u);
}

}  // namespace
}  // namespace signcom::app
