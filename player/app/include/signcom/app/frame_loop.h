#pragma once
// The frame loop: per frame, evaluate the timeline (sample, blend, IK), hand the result to the
// FrameSink, pace. Frames run at 1/fps steps of timeline time, either paced by CLOCK_MONOTONIC
// (realtime) or as fast as possible on a simulated clock; with a simulated clock the loop waits,
// after each frame, until the streamer has handled the prefetch requests that frame issued (the
// streamer's share of a real frame period), so that prefetch works as it would in real time.
// Before the first frame, preroll() evaluates t = 0 once (sizing the timeline's buffers) and waits
// for the streamer to be idle. No allocation in step() after the first frame (issue 4).

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "signcom/anim/timeline.h"
#include "signcom/app/frame_sink.h"
#include "signcom/app/frame_times.h"
#include "signcom/core/error.h"
#include "signcom/stream/streamer.h"

namespace signcom::app {

struct FrameLoopConfig {
  double fps = 60.0;
  double duration = 1.0;  // seconds of timeline time; frames = floor(duration x fps) + 1
  bool realtime = false;
};

struct LoopStats {
  std::uint64_t frames = 0;
  std::uint64_t underruns = 0;         // controller samples that found data missing (Timeline)
  std::uint64_t stream_underruns = 0;  // streamer sample calls that found a fragment not decoded
  std::uint64_t damaged = 0;           // fragments the streamer found damaged
  std::uint64_t late_frames = 0;       // realtime: frames that ended after their deadline
  double anim_us_p50 = 0.0;            // Timeline::evaluate per frame, microseconds (percentiles over
                                       // the last FrameTimes::kWindow frames; max over all)
  double anim_us_p99 = 0.0;
  double anim_us_max = 0.0;
  std::uint64_t commands = 0;          // utterances taken from the CommandSource
  // Rendering (display other than none; filled from RenderSink::stats, render_sink.h): wall time
  // of FrameSink::present per frame (draw, read-back, swap / flip), its part outside the GL driver,
  // and the interval between successive present timestamps (FrameTiming::present_ns).
  std::uint64_t rendered_frames = 0;
  double frame_ms_p50 = 0.0;
  double frame_ms_p99 = 0.0;
  double frame_ms_max = 0.0;
  double render_cpu_us_p50 = 0.0;
  double render_cpu_us_p99 = 0.0;
  double present_interval_ms_p50 = 0.0;
  double present_interval_ms_p99 = 0.0;
};

// Turns a command into the timeline that replaces the current one (allocates: called only when a
// command arrives).
using Replanner = std::function<Result<anim::Timeline>(const Command&)>;

class FrameLoop {
 public:
  // `timeline`, `sink` and `streamer` (may be null: the timeline's source is then whatever it was
  // given) must outlive the loop.
  FrameLoop(anim::Timeline& timeline, FrameSink& sink, stream::Streamer* streamer, FrameLoopConfig config);

  // Incoming utterances: polled once per frame, before the timeline is sampled; a new timeline
  // replaces the current one at that frame, which samples it at t = one frame period (its t = 0 is
  // the previous frame, whose pose a handover hold can keep).
  void set_commands(CommandSource* source, Replanner replan);
  // Called after each frame's present() with that frame (the socket's events, issue 7).
  void set_observer(std::function<void(const FrameOutput&)> observer) { observer_ = std::move(observer); }
  // Realtime only: called after each frame instead of sleeping until the next frame's deadline
  // (CLOCK_MONOTONIC ns); it must return at (or just after) that deadline and may do bounded work
  // meanwhile (the socket, issue 7). Default: clock_nanosleep until the deadline.
  void set_idle_wait(std::function<void(std::int64_t deadline_ns)> wait) { idle_wait_ = std::move(wait); }
  // Ends the run after the current frame (step() then returns false).
  void stop() { frame_total_ = std::min(frame_total_, frame_ + 1); }

  // Evaluates t = 0 once and waits (at most `timeout_ms`) for the streamer to be idle.
  void preroll(int timeout_ms = 5000);
  // One frame; false once the duration is over.
  bool step();
  // preroll() then step() until done; returns the statistics.
  LoopStats run();
  LoopStats stats();

  std::uint64_t frame() const { return frame_; }
  std::uint64_t frame_count() const { return frame_total_; }

 private:
  anim::Timeline* timeline_;
  FrameSink& sink_;
  stream::Streamer* streamer_;
  FrameLoopConfig config_;
  CommandSource* commands_ = nullptr;
  Replanner replan_;
  std::function<void(const FrameOutput&)> observer_;
  std::function<void(std::int64_t)> idle_wait_;
  std::optional<anim::Timeline> replaced_;  // owns a timeline made from a command
  Command command_;
  double time_origin_ = 0.0;
  std::uint64_t frame_ = 0, frame_total_ = 0, command_count_ = 0, late_ = 0;
  std::int64_t start_ns_ = 0;
  std::uint64_t preroll_underruns_ = 0;
  std::uint64_t preroll_stream_underruns_ = 0;
  std::vector<glm::quat> rot_;
  std::vector<glm::vec3> trans_;
  std::vector<glm::vec3> markers_;
  std::vector<std::uint8_t> valid_;
  // Timeline::evaluate per frame, microseconds: the last FrameTimes::kWindow frames (frame_times.h).
  std::optional<FrameTimes> anim_us_;
};

}  // namespace signcom::app
