#include "signcom/app/frame_loop.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "signcom/platform/clock.h"

namespace signcom::app {
namespace {

using platform::monotonic_ns;  // the project's one time base (platform/clock.h)

void sleep_until_ns(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace

FrameLoop::FrameLoop(anim::Timeline& timeline, FrameSink& sink, stream::Streamer* streamer, FrameLoopConfig config)
    : timeline_(&timeline), sink_(sink), streamer_(streamer), config_(config) {
  const std::size_t n = timeline.skeleton().joint_count();
  rot_.resize(n);
  trans_.resize(n);
  markers_.resize(timeline.options().marker_count);
  valid_.resize(timeline.options().marker_count);
  frame_total_ = static_cast<std::uint64_t>(std::floor(std::max(0.0, config_.duration) * config_.fps)) + 1;
  anim_us_.emplace(frame_total_);
}

void FrameLoop::set_commands(CommandSource* source, Replanner replan) {
  commands_ = source;
  replan_ = std::move(replan);
}

void FrameLoop::preroll(int timeout_ms) {
  timeline_->prepare();
  timeline_->evaluate(0.0, anim::PoseView{rot_, trans_}, anim::MarkerView{markers_, valid_});
  if (streamer_) streamer_->wait_idle(std::chrono::milliseconds(timeout_ms));
  preroll_underruns_ = timeline_->underrun_count();
  // The preroll asks for the first fragments and samples before they are decoded (the timeline's
  // gaze look-ahead too): those misses are the preroll's, not the run's.
  preroll_stream_underruns_ = streamer_ ? streamer_->stats().underruns : 0;
  start_ns_ = monotonic_ns();
}

bool FrameLoop::step() {
  if (frame_ >= frame_total_) return false;
  const double t_abs = static_cast<double>(frame_) / config_.fps;
  if (commands_ && commands_->poll(command_)) {
    if (auto tl = replan_(command_)) {
      tl->set_source(timeline_->source());
      replaced_.emplace(std::move(*tl));
      timeline_ = &*replaced_;
      // The new timeline's t = 0 is the previous frame (whose pose its handover hold keeps), so this
      // frame already samples one period into it: its first sign's transition has begun (non-zero
      // weight) in the very frame that takes it over, instead of one frame later.
      time_origin_ = t_abs - 1.0 / config_.fps;
      ++command_count_;
    }
  }
  if (streamer_) streamer_->begin_frame();
  const std::int64_t sampled_ns = monotonic_ns();
  const auto a = std::chrono::steady_clock::now();
  const anim::FrameInfo info =
      timeline_->evaluate(t_abs - time_origin_, anim::PoseView{rot_, trans_}, anim::MarkerView{markers_, valid_});
  const auto b = std::chrono::steady_clock::now();
  anim_us_->add(std::chrono::duration<float, std::micro>(b - a).count());
  FrameOutput out;
  out.index = frame_;
  out.time = t_abs - time_origin_;
  out.rotations = rot_;
  out.translations = trans_;
  out.markers = markers_;
  out.marker_valid = valid_;
  out.blink = info.blink;
  out.sampled_ns = sampled_ns;
  sink_.present(out);
  if (observer_) observer_(out);
  ++frame_;
  if (config_.realtime) {
    const auto deadline = start_ns_ + static_cast<std::int64_t>(static_cast<double>(frame_) / config_.fps * 1e9);
    if (monotonic_ns() > deadline) ++late_;
    if (idle_wait_) {
      idle_wait_(deadline);
    } else {
      sleep_until_ns(deadline);
    }
  } else if (streamer_) {
    // Simulated clock: the streamer gets the time it would have had during a real frame period.
    streamer_->wait_idle(std::chrono::milliseconds(1000));
  }
  return frame_ < frame_total_;
}

LoopStats FrameLoop::run() {
  preroll();
  while (step()) {
  }
  return stats();
}

LoopStats FrameLoop::stats() {
  LoopStats s;
  s.frames = frame_;
  s.underruns = timeline_->underrun_count() - (replaced_ ? 0 : preroll_underruns_);
  if (streamer_) {
    const stream::StreamStats st = streamer_->stats();
    s.stream_underruns = st.underruns - (replaced_ ? 0 : preroll_stream_underruns_);
    s.damaged = st.damaged;
  }
  s.late_frames = late_;
  s.commands = command_count_;
  s.anim_us_p50 = anim_us_->percentile(0.5);
  s.anim_us_p99 = anim_us_->percentile(0.99);
  s.anim_us_max = anim_us_->max();
  return s;
}

}  // namespace signcom::app
