#include "signcom/app/frame_loop.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>

#include <nlohmann/json.hpp>

#include "probe_run.h"
#include "signcom/face/face_job.h"
#include "signcom/ipc/server.h"
#include "signcom/ipc/systemd.h"
#include "signcom/platform/clock.h"
#include "watchdog.h"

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

float micros(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<float, std::micro>(d).count();
}

}  // namespace

FrameLoop::FrameLoop(anim::Timeline& timeline, FrameSink& sink, stream::Streamer* streamer,
                     FrameLoopConfig config, FrameParts parts)
    : timeline_(&timeline), sink_(sink), streamer_(streamer), config_(config), parts_(parts) {
  const std::size_t n = timeline.skeleton().joint_count();
  rot_.resize(n);
  trans_.resize(n);
  markers_.resize(timeline.options().marker_count);
  valid_.resize(timeline.options().marker_count);
  frame_total_ = static_cast<std::uint64_t>(std::floor(std::max(0.0, config_.duration) * config_.fps)) + 1;
  anim_us_.emplace(frame_total_);
  face_us_.emplace(frame_total_);
  outputs_.reserve(64);
  if (parts_.face) face_weights_.assign(parts_.face->blendshape_count(), 0.0f);
  if (parts_.director) apply_settings(true);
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
  const std::int64_t frame_start_ns = monotonic_ns();

  // 1. Requests -> the Director. With waits between frames (realtime) most requests were served
  // there; this poll just before sampling takes only a few lines.
  if (parts_.server) {
    if (!ready_sent_) {
      ready_sent_ = true;
      (void)ipc::notify("READY=1");
    }
    if (parts_.stop_flag && *parts_.stop_flag != 0) stop();
    if (parts_.systemd) parts_.systemd->tick(frame_start_ns);
    parts_.server->poll(0, waits_seen_ ? kFrameStartLinesPerClient : 0);
    serve_requests();
  }

  // 2. The Director: the timeline that takes over at this frame.
  if (parts_.director) {
    if (auto tl = parts_.director->begin_frame(outputs_)) install(std::move(*tl), t_abs);
    carry_out();
  }

  // 3. The timeline.
  if (streamer_) streamer_->begin_frame();
  const std::int64_t sampled_ns = monotonic_ns();
  const auto a = std::chrono::steady_clock::now();
  const anim::FrameInfo info = timeline_->evaluate(t_abs - time_origin_, anim::PoseView{rot_, trans_},
                                                   anim::MarkerView{markers_, valid_});
  const auto b = std::chrono::steady_clock::now();
  anim_us_->add(micros(b - a));

  FrameOutput out;
  out.index = frame_;
  out.time = t_abs - time_origin_;
  out.rotations = rot_;
  out.translations = trans_;
  out.markers = markers_;
  out.marker_valid = valid_;
  out.blink = info.blink;
  out.sampled_ns = sampled_ns;

  // 4. The face model.
  run_face_job(out);

  // 5. Present: retarget, draw, present (the sink). The probe decides the marker patch first.
  if (parts_.probe) {
    std::optional<std::pair<std::uint64_t, std::size_t>> starting;
    if (parts_.director)
      if (const auto s = parts_.director->sign_starting(out.time)) starting.emplace(s->utterance, s->sign);
    out.marker = parts_.probe->before_present(out, starting);
  }
  if (parts_.watchdog && watchdog_armed_) parts_.watchdog->beat(frame_);
  sink_.present(out);
  const std::int64_t shown_ns = monotonic_ns();

  // 6. Observe: the probe, the frame times, the watchdog (armed once the first present returned:
  // it compiles the shaders and uploads the avatar, which takes seconds on a slow board).
  if (parts_.probe) parts_.probe->after_present(sink_.last_present(), shown_ns);
  frame_ms_.add(static_cast<float>(static_cast<double>(shown_ns - frame_start_ns) * 1e-6));
  if (last_shown_ns_ != 0)
    interval_ms_.add(static_cast<float>(static_cast<double>(shown_ns - last_shown_ns_) * 1e-6));
  last_shown_ns_ = shown_ns;
  if (parts_.watchdog && !watchdog_armed_) {
    watchdog_armed_ = true;
    parts_.watchdog->beat(frame_);
  }

  // 7. Publish: the events this frame completes.
  if (parts_.director) {
    director::ShownFrame shown;
    shown.time = out.time;
    shown.shown_ns = shown_ns;
    shown.rotations = rot_;
    shown.stream_underruns = streamer_ ? streamer_->stats().underruns : 0;
    parts_.director->frame_shown(shown, outputs_);
    carry_out();
  }

  // 8. Pace.
  ++frame_;
  pace();
  return frame_ < frame_total_;
}

void FrameLoop::run_face_job(FrameOutput& out) {
  if (!parts_.face) return;
  const auto a = std::chrono::steady_clock::now();
  parts_.face->run(out.markers, out.marker_valid, out.blink, face_weights_);
  face_us_->add(micros(std::chrono::steady_clock::now() - a));
  out.face_weights = face_weights_;
}

void FrameLoop::serve_requests() {
  while (const ipc::Incoming* in = parts_.server->next_request()) handle_request(*in);
}

void FrameLoop::handle_request(const ipc::Incoming& in) {
  ipc::Server* server = parts_.server;
  try {
    if (parts_.director && parts_.director->handle(in, outputs_)) {
      carry_out();
    } else if (server == nullptr) {
      return;
    } else if (const auto* s = in.command ? std::get_if<ipc::StatsCommand>(&*in.command) : nullptr) {
      server->reply(in.client, in.request_id,
                    ipc::stats_json(server->stats(), server->client_count(), player_stats_json(s->reset)));
    } else {
      server->reply_error(in.client, in.request_id,
                          Error{ErrorCode::unsupported, "command", "not served by this player"});
    }
  } catch (const std::exception& e) {
    outputs_.clear();
    if (server)
      server->reply_error(in.client, in.request_id,
                          Error{ErrorCode::io, "dispatcher", std::string("internal error: ") + e.what()});
  }
}

void FrameLoop::carry_out() {
  ipc::Server* server = parts_.server;
  for (const director::Output& o : outputs_) {
    if (const auto* p = std::get_if<director::Prefetch>(&o)) {
      if (streamer_) streamer_->prefetch(p->sequence, p->frame_in, p->frame_out, p->parts);
    } else if (const auto* c = std::get_if<director::SettingChanged>(&o)) {
      if (c->property == ipc::Property::camera) {
        (void)sink_.set_camera(parts_.director->settings().camera);
      } else {
        apply_settings(false);
      }
    } else if (server == nullptr) {
      continue;
    } else if (const auto* r = std::get_if<director::Reply>(&o)) {
      if (r->error) {
        server->reply_error(r->client, r->request_id, *r->error);
      } else {
        server->reply(r->client, r->request_id, r->data);
      }
    } else if (const auto* a = std::get_if<director::Accepted>(&o)) {
      server->publish_accepted(a->plan, a->received_ns, a->request_id);
      if (parts_.probe) parts_.probe->on_accepted(a->plan, a->received_ns);
    } else if (const auto* e = std::get_if<director::Event>(&o)) {
      server->publish(e->view());
    }
  }
  outputs_.clear();
}

void FrameLoop::install(anim::Timeline timeline, double t_abs) {
  timeline.set_source(timeline_->source());
  replaced_.emplace(std::move(timeline));
  timeline_ = &*replaced_;
  // The new timeline's t = 0 is the previous frame (whose pose its handover hold keeps), so this
  // frame already samples one period into it: its first sign's transition has begun (non-zero
  // weight) in the very frame that takes it over, instead of one frame later.
  time_origin_ = t_abs - 1.0 / config_.fps;
  ++command_count_;
  apply_settings(true);
}

void FrameLoop::apply_settings(bool immediate) {
  const director::Settings& s = parts_.director->settings();
  const anim::GazeSource gaze = s.gaze == director::Gaze::generated ? anim::GazeSource::generated
                                : s.gaze == director::Gaze::viewer  ? anim::GazeSource::viewer
                                                                    : anim::GazeSource::off;
  timeline_->set_gaze_source(gaze, immediate);
  timeline_->set_idle_motion(s.idle, immediate);
}

void FrameLoop::pace() {
  if (config_.realtime) {
    const auto deadline =
        start_ns_ + static_cast<std::int64_t>(static_cast<double>(frame_) / config_.fps * 1e9);
    if (monotonic_ns() > deadline) ++late_;
    if (!parts_.server) {
      sleep_until_ns(deadline);
      return;
    }
    // The socket is served until the deadline, so that a request is answered, planned and its first
    // fragments prefetched as soon as it arrives; the timeline change itself happens in the next
    // frame's step 2. Each poll_until() does bounded work, so the frame starts at most that much
    // after its deadline.
    waits_seen_ = true;
    while (monotonic_ns() < deadline) {
      parts_.server->poll_until(deadline);
      serve_requests();
      if (parts_.stop_flag && *parts_.stop_flag != 0) break;
    }
  } else if (streamer_) {
    // Simulated clock: the streamer gets the time it would have had during a real frame period.
    streamer_->wait_idle(std::chrono::milliseconds(1000));
  }
}

std::string FrameLoop::player_stats_json(bool reset) {
  auto add = [](nlohmann::json& j, const FrameTimes& t, const std::string& name) {
    j[name + "_ms_p50"] = t.percentile(0.5);
    j[name + "_ms_p99"] = t.percentile(0.99);
    j[name + "_ms_max"] = t.max();
  };
  nlohmann::json j = {{"frames", frame_ms_.count()}};
  add(j, frame_ms_, "frame");
  add(j, interval_ms_, "interval");
  if (reset) {
    frame_ms_.reset();
    interval_ms_.reset();
  }
  return j.dump();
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
  s.face_us_p50 = face_us_->percentile(0.5);
  s.face_us_p99 = face_us_->percentile(0.99);
  return s;
}

}  // namespace signcom::app
