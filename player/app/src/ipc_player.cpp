#include "ipc_player.h"

#include <signal.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <ostream>

#include "signcom/core/body_part.h"
#include "signcom/ipc/systemd.h"
#include "signcom/platform/clock.h"

namespace signcom::app {
namespace {

using platform::monotonic_ns;  // the project's one time base (platform/clock.h)

std::int64_t to_ns(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

volatile sig_atomic_t g_stop = 0;
void on_stop_signal(int) { g_stop = 1; }

}  // namespace

Result<plan::Utterance> to_utterance(const ipc::SayRequest& request, double speed_multiplier) {
  plan::Utterance u;
  u.signs.reserve(request.glosses.size());
  for (std::size_t i = 0; i < request.glosses.size(); ++i) {
    const ipc::SayItem& item = request.glosses[i];
    plan::SignRequest r;
    r.gloss = item.gloss;
    r.reverse = item.reverse;
    r.speed = item.speed * speed_multiplier;
    r.repeat = item.repeat;
    r.where = "glosses[" + std::to_string(i) + "]";
    if (item.location) {
      if (item.location->position) {
        const auto& p = *item.location->position;
        // Socket: metres, x to the avatar's right. Model space: cm, x toward the signer's left.
        r.location = glm::vec3(static_cast<float>(-100.0 * p[0]), static_cast<float>(100.0 * p[1]),
                               static_cast<float>(100.0 * p[2]));
      } else {
        const auto locus = plan::locus_position(item.location->name);
        if (!locus)
          return fail(ErrorCode::not_found, r.where + ".location",
                      "unknown locus '" + item.location->name +
                          "'; expected left, right, centre, center, up, down, far or near");
        r.location = *locus;
      }
    }
    u.signs.push_back(std::move(r));
  }
  u.clauses.push_back(plan::Clause{0, static_cast<std::uint32_t>(u.signs.size()), plan::ClauseKind::statement});
  return u;
}

IpcPlayer::IpcPlayer(const plan::Planner& planner, stream::Streamer* streamer, double fps)
    : planner_(planner), streamer_(streamer), fps_(fps), watchdog_(ipc::Watchdog::from_environment()) {
  last_rotations_.assign(planner.pack().skeleton().joint_count(), glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  deferred_.reserve(64);
  if (streamer_) stream_underruns_ = streamer_->stats().underruns;
}

Result<void> IpcPlayer::open(const ipc::ServerConfig& config) {
  auto s = ipc::Server::open(config, *this);
  if (!s) return std::unexpected(s.error());
  server_ = std::move(*s);
  return {};
}

void IpcPlayer::attach(FrameLoop& loop) {
  loop_ = &loop;
  loop.set_commands(this, [this](const Command&) { return handover(); });
  loop.set_observer([this](const FrameOutput& frame) { observe(frame); });
  loop.set_idle_wait([this](std::int64_t deadline_ns) { wait_until(deadline_ns); });
}

Result<IpcPlayer::Utterance> IpcPlayer::make_utterance(const ipc::SayRequest& request) {
  auto u = to_utterance(request, speed_);
  if (!u) return std::unexpected(u.error());
  plan::PlanOptions po;
  po.fingerspell = request.fingerspell;
  auto p = planner_.plan(*u, po);
  if (!p) return std::unexpected(p.error());
  Utterance out;
  out.id = next_id_++;
  out.received_ns = request.received_ns;
  out.plan = std::move(*p);
  out.times.reserve(out.plan.signs.size());
  for (const plan::PlannedSign& s : out.plan.signs) out.times.push_back({s.start - s.transition_in, s.end});
  out.planned_ns = monotonic_ns();
  if (planned_hook_) planned_hook_(out.id, out.plan, out.received_ns, out.planned_ns);
  auto tl = planner_.build_timeline(out.plan);
  if (!tl) return std::unexpected(tl.error());
  out.timeline.emplace(std::move(*tl));
  prefetch_start(out);
  return out;
}

void IpcPlayer::prefetch_start(const Utterance& u) {
  if (!streamer_ || !u.timeline || !prefetch_accepted_) return;
  const anim::Timeline& tl = *u.timeline;
  const double ahead = tl.options().prefetch_ahead;
  for (std::size_t i = 0; i < tl.controller_count(); ++i) {
    const anim::ControllerInfo c = tl.controller(static_cast<anim::ControllerId>(i));
    const auto* p = c.spec ? std::get_if<anim::PlaybackParams>(&c.spec->params) : nullptr;
    if (p && c.start <= ahead)
      streamer_->prefetch(p->motion.sequence, p->motion.frame_in, p->motion.frame_out, c.spec->parts);
  }
}

ipc::PlanSummary IpcPlayer::summary(const Utterance& u, std::int64_t expected_start_ns) const {
  ipc::PlanSummary s;
  s.utterance = u.id;
  s.signs.reserve(u.plan.signs.size());
  for (std::size_t i = 0; i < u.plan.signs.size(); ++i) {
    const plan::PlannedSign& p = u.plan.signs[i];
    ipc::PlannedSign q;
    q.gloss = p.gloss;
    q.fingerspelled = p.fingerspelled;
    if (p.occurrence) {
      q.sequence = p.occurrence->sequence;
      q.frame_in = p.occurrence->frame_in;
      q.frame_out = p.occurrence->frame_out;
    }
    q.start_offset_ns = to_ns(u.times[i].visible);
    q.duration_ns = to_ns(u.times[i].end - u.times[i].visible);
    s.signs.push_back(std::move(q));
  }
  s.fingerspelled_words = u.plan.fingerspelled;
  s.expected_duration_ns = to_ns(u.plan.duration);
  s.expected_start_ns = expected_start_ns + (u.times.empty() ? 0 : to_ns(u.times[0].visible));
  s.planned_ns = u.planned_ns;
  return s;
}

double IpcPlayer::queued_seconds() const {
  double total = 0.0;
  auto last_end = [](const Utterance& u) { return u.times.empty() ? 0.0 : u.times.back().end; };
  if (current_) total += std::max(0.0, last_end(*current_) - last_time_);
  if (next_) total += last_end(*next_);
  for (const Utterance& u : pending_) total += last_end(u);
  return total;
}

void IpcPlayer::done(const Utterance& u, ipc::DoneReason reason) {
  deferred_.push_back({u.id, reason, u.received_ns, u.planned_ns});
}

void IpcPlayer::publish_deferred() {
  for (const Deferred& d : deferred_) {
    if (!server_) break;
    ipc::Event e;
    e.kind = ipc::EventKind::utterance_done;
    e.utterance = d.id;
    e.reason = d.reason;
    e.received_ns = d.received_ns;
    e.planned_ns = d.planned_ns;
    e.shown_ns = last_shown_ns_;
    server_->publish(e);
  }
  deferred_.clear();
}

Result<ipc::PlanSummary> IpcPlayer::say(const ipc::SayRequest& request) {
  auto u = make_utterance(request);
  if (!u) return std::unexpected(u.error());
  const std::int64_t now = monotonic_ns();
  if (request.priority == ipc::Priority::interrupt) {
    for (const Utterance& p : pending_) done(p, ipc::DoneReason::cancelled);
    pending_.clear();
    if (next_) done(*next_, ipc::DoneReason::cancelled);
    if (current_) done(*current_, ipc::DoneReason::cancelled);
    current_.reset();
    const ipc::PlanSummary s = summary(*u, now);
    next_ = std::move(*u);
    switch_ = true;
    return s;
  }
  const ipc::PlanSummary s = summary(*u, now + to_ns(queued_seconds()));
  pending_.push_back(std::move(*u));
  return s;
}

Result<ipc::PlanSummary> IpcPlayer::replace(ipc::UtteranceId utterance, const ipc::SayRequest& request) {
  auto match = [utterance](const Utterance& u) { return u.id == utterance; };
  const auto it = std::find_if(pending_.begin(), pending_.end(), match);
  const bool playing = current_ && current_->id == utterance;
  const bool taking_over = next_ && next_->id == utterance;
  if (!playing && !taking_over && it == pending_.end())
    return fail(ErrorCode::not_found, "utterance",
                "utterance " + std::to_string(utterance) + " is neither pending nor playing");
  auto u = make_utterance(request);
  if (!u) return std::unexpected(u.error());
  const std::int64_t now = monotonic_ns();
  if (playing || taking_over) {
    done(playing ? *current_ : *next_, ipc::DoneReason::replaced);
    current_.reset();
    const ipc::PlanSummary s = summary(*u, now);
    next_ = std::move(*u);
    switch_ = true;
    return s;
  }
  done(*it, ipc::DoneReason::replaced);
  *it = std::move(*u);
  return summary(*it, now + to_ns(queued_seconds()));
}

Result<std::vector<ipc::UtteranceId>> IpcPlayer::cancel(std::optional<ipc::UtteranceId> utterance) {
  std::vector<ipc::UtteranceId> ids;
  auto cancel_shown = [&](std::optional<Utterance>& u) {
    if (!u || (utterance && u->id != *utterance)) return;
    ids.push_back(u->id);
    done(*u, ipc::DoneReason::cancelled);
    u.reset();
    switch_ = true;  // blend what plays (or was about to) to idle
  };
  cancel_shown(current_);
  cancel_shown(next_);
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (!utterance || it->id == *utterance) {
      ids.push_back(it->id);
      done(*it, ipc::DoneReason::cancelled);
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  if (utterance && ids.empty())
    return fail(ErrorCode::not_found, "utterance",
                "utterance " + std::to_string(*utterance) + " is neither pending nor playing");
  return ids;
}

Result<std::vector<ipc::GlossCount>> IpcPlayer::list_glosses() {
  std::vector<ipc::GlossCount> out;
  for (const index::GlossCount& g : planner_.index().list_glosses()) out.push_back({std::string(g.gloss), g.count});
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.gloss < b.gloss; });
  return out;
}

Result<ipc::PropertyValue> IpcPlayer::get_property(ipc::Property property) {
  switch (property) {
    case ipc::Property::speed: return ipc::PropertyValue(speed_);
    case ipc::Property::camera: return ipc::PropertyValue(camera_);
    case ipc::Property::idle: return ipc::PropertyValue(idle_);
    case ipc::Property::gaze: return ipc::PropertyValue(gaze_);
  }
  return fail(ErrorCode::bad_value, "property", "unknown property");
}

Result<void> IpcPlayer::set_property(ipc::Property property, const ipc::PropertyValue& value) {
  switch (property) {
    case ipc::Property::speed:
      if (const double* v = std::get_if<double>(&value)) {
        speed_ = *v;
        return {};
      }
      break;
    case ipc::Property::camera:
      if (const std::string* v = std::get_if<std::string>(&value)) {
        if (std::find(std::begin(kCameraPresets), std::end(kCameraPresets), *v) == std::end(kCameraPresets))
          return fail(ErrorCode::not_found, "value",
                      "unknown camera preset '" + *v + "'; expected upper_body, face or full_body");
        camera_ = *v;
        if (camera_hook_) camera_hook_(camera_);
        return {};
      }
      break;
    case ipc::Property::idle:
    case ipc::Property::gaze:
      if (const bool* v = std::get_if<bool>(&value)) {
        (property == ipc::Property::idle ? idle_ : gaze_) = *v;
        return {};
      }
      break;
  }
  return fail(ErrorCode::bad_value, "value", "wrong type for property " + std::string(ipc::to_string(property)));
}

bool IpcPlayer::poll(Command&) {
  if (!ready_sent_) {
    ready_sent_ = true;
    (void)ipc::notify("READY=1");
  }
  if (g_stop != 0 && loop_) loop_->stop();
  frame_start_ns_ = monotonic_ns();
  // While the loop waits between frames the socket is served there, and this poll just before
  // sampling takes only a few lines; without waits (simulated clock) it takes the full budget.
  if (server_) server_->poll(0, waits_seen_ ? kFrameStartLinesPerClient : 0);
  watchdog_.tick(frame_start_ns_);
  // A queued utterance about to take over: its first fragments again, in case they were evicted
  // while it waited.
  if (!pending_.empty() && !pending_.front().prefetched_near && pending_.front().timeline && !next_ &&
      (!current_ || current_->times.empty() ||
       current_->times.back().end - last_time_ <= pending_.front().timeline->options().prefetch_ahead)) {
    pending_.front().prefetched_near = true;
    prefetch_start(pending_.front());
  }
  // The next queued utterance takes over once the playing one's last sign has ended.
  if (!switch_ && !pending_.empty() && (!current_ || current_->next_end == current_->times.size())) {
    if (current_) done(*current_, ipc::DoneReason::finished);
    current_.reset();
    next_ = std::move(pending_.front());
    pending_.pop_front();
    switch_ = true;
  }
  publish_deferred();
  if (!switch_) return false;
  switch_ = false;
  return true;
}

Result<anim::Timeline> IpcPlayer::handover() {
  static const plan::Plan kIdle;
  Result<anim::Timeline> tl = next_ && next_->timeline ? Result<anim::Timeline>(std::move(*next_->timeline))
                                                       : planner_.build_timeline(next_ ? next_->plan : kIdle);
  if (next_) next_->timeline.reset();
  if (tl && have_pose_) {
    anim::KeyPose key;
    key.time = 0.0;
    key.joints.reserve(last_rotations_.size());
    for (std::size_t j = 0; j < last_rotations_.size(); ++j)
      key.joints.push_back({static_cast<std::uint16_t>(j), last_rotations_[j]});
    anim::KeyframeParams kp;
    kp.keys.push_back(std::move(key));
    anim::ControllerSpec hold;
    hold.label = "handover/hold";
    hold.parts = static_cast<PartMask>(kAllPartsMask & ~part_bit(BodyPart::Face));
    hold.start = 0.0;
    hold.duration = kHandoverFade;
    hold.fade_out = kHandoverFade;
    hold.priority = kHoldPriority;
    hold.params = std::move(kp);
    if (auto r = tl->add_controller(anim::Timeline::kRoot, std::move(hold)); !r) tl = std::unexpected(r.error());
  }
  if (!tl) {
    if (server_) {
      const std::string message = "cannot build the timeline: " + tl.error().to_string();
      ipc::Event e;
      e.kind = ipc::EventKind::error;
      e.utterance = next_ ? next_->id : 0;
      e.message = message;
      server_->publish(e);
    }
    next_.reset();
    return std::unexpected(tl.error());
  }
  current_ = std::move(next_);
  next_.reset();
  return tl;
}

std::optional<ipc::EventKind> IpcPlayer::next_sign_event(const Utterance& u, double t, std::size_t& start,
                                                         std::size_t& end) {
  if (end < start) {
    if (!(t >= u.times[end].end)) return std::nullopt;
    ++end;
    return ipc::EventKind::sign_end;
  }
  if (start >= u.times.size()) return std::nullopt;
  const plan::PlannedSign& p = u.plan.signs[start];
  // Its first controller takes weight just after its start (a fade in), at its start without one.
  const double v = u.times[start].visible;
  if (!(t > v || (p.transition_in <= 0.0 && t >= v))) return std::nullopt;
  ++start;
  return ipc::EventKind::sign_start;
}

std::optional<IpcPlayer::SignRef> IpcPlayer::sign_starting(double t) const {
  if (!current_) return std::nullopt;
  std::size_t start = current_->next_start, end = current_->next_end;
  while (auto kind = next_sign_event(*current_, t, start, end))
    if (*kind == ipc::EventKind::sign_start) return SignRef{current_->id, start - 1};
  return std::nullopt;
}

void IpcPlayer::emit_sign_events(Utterance& u, double t, std::int64_t shown_ns) {
  auto publish = [&](ipc::EventKind kind, std::size_t i) {
    ipc::Event e;
    e.kind = kind;
    e.utterance = u.id;
    e.sign_index = static_cast<std::int32_t>(i);
    e.gloss = u.plan.signs[i].gloss;
    e.received_ns = u.received_ns;
    e.planned_ns = u.planned_ns;
    e.shown_ns = shown_ns;
    server_->publish(e);
  };
  while (auto kind = next_sign_event(u, t, u.next_start, u.next_end))
    publish(*kind, *kind == ipc::EventKind::sign_end ? u.next_end - 1 : u.next_start - 1);
}

void IpcPlayer::observe(const FrameOutput& frame) {
  const std::int64_t shown = monotonic_ns();
  if (frame_start_ns_ != 0) {
    frame_ms_.add(static_cast<float>(static_cast<double>(shown - frame_start_ns_) * 1e-6));
  }
  if (last_shown_ns_ != 0) {
    interval_ms_.add(static_cast<float>(static_cast<double>(shown - last_shown_ns_) * 1e-6));
  }
  const std::size_t n = std::min(last_rotations_.size(), frame.rotations.size());
  std::copy_n(frame.rotations.begin(), n, last_rotations_.begin());
  have_pose_ = true;
  last_time_ = frame.time;
  last_shown_ns_ = shown;
  if (!server_) return;
  if (current_) {
    emit_sign_events(*current_, frame.time, shown);
    if (frame.time >= current_->plan.duration) {
      done(*current_, ipc::DoneReason::finished);
      current_.reset();
      publish_deferred();
    }
  }
  if (streamer_) {
    const std::uint64_t u = streamer_->stats().underruns;
    if (u != stream_underruns_) {
      stream_underruns_ = u;
      ++underrun_frames_;
    }
    if (underrun_frames_ > 0 &&
        static_cast<double>(shown - last_underrun_event_ns_) >= kUnderrunEventPeriod * 1e9) {
      ipc::Event e;
      e.kind = ipc::EventKind::underrun;
      e.utterance = current_ ? current_->id : 0;
      e.count = underrun_frames_;
      e.shown_ns = shown;
      e.message = "motion data not decoded in time; the last pose was held";
      server_->publish(e);
      underrun_frames_ = 0;
      last_underrun_event_ns_ = shown;
    }
  }
}

void IpcPlayer::wait_until(std::int64_t deadline_ns) {
  if (!server_) {
    const timespec ts{static_cast<time_t>(deadline_ns / 1000000000),
                      static_cast<long>(deadline_ns % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
    return;
  }
  waits_seen_ = true;
  // Each poll_until() call does bounded work, so the frame starts at most that much after its deadline.
  while (monotonic_ns() < deadline_ns) {
    server_->poll_until(deadline_ns);
    publish_deferred();
    if (g_stop != 0) break;
  }
}

Result<std::string> IpcPlayer::stats(bool reset) {
  auto summary_of = [](const FrameTimes& t, std::string_view name) {
    std::string s;
    const std::string key(name);
    s += "\"" + key + "_ms_p50\":" + std::to_string(t.percentile(0.5));
    s += ",\"" + key + "_ms_p99\":" + std::to_string(t.percentile(0.99));
    s += ",\"" + key + "_ms_max\":" + std::to_string(t.max());
    return s;
  };
  std::string out = "{\"frames\":" + std::to_string(frame_ms_.count()) + "," + summary_of(frame_ms_, "frame") +
                    "," + summary_of(interval_ms_, "interval");
  out += "}";
  if (reset) {
    frame_ms_.reset();
    interval_ms_.reset();
  }
  return out;
}

Result<std::unique_ptr<IpcPlayer>> start_socket(const PlayerOptions& options, Session& session, FrameLoop& loop,
                                                std::ostream& log) {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  sigaction(SIGPIPE, &ign, nullptr);

  auto ipc = std::make_unique<IpcPlayer>(*session.planner, session.streamer.get(), options.fps);
  ipc->set_camera(options.camera);
  ipc::ServerConfig config;
  config.socket_path = options.socket.value_or("");
  config.max_clients = options.socket_max_clients;
  config.allowed_uids.assign(options.socket_allow_uids.begin(), options.socket_allow_uids.end());
  config.allowed_gids.assign(options.socket_allow_gids.begin(), options.socket_allow_gids.end());
  config.allow_own_uid = options.socket_allow_own_uid;
  if (auto r = ipc->open(config); !r) return std::unexpected(r.error());
  ipc->attach(loop);
  const std::string& path = ipc->server()->socket_path();
  log << "signcom-player: listening on " << (path.empty() ? std::string("an inherited socket") : path) << '\n'
      << std::flush;
  return ipc;
}

}  // namespace signcom::app
