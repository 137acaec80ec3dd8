#include "signcom/latency/probe.h"

#include <cassert>

namespace signcom::latency {

LatencyProbe::LatencyProbe(ProbeLog& log, platform::Gpio* gpio, ProbeConfig config)
    : log_(log), gpio_(gpio), config_(config) {
  assert(config_.marker_frames >= 1);
}

void LatencyProbe::log(const ProbeEvent& event) {
  if (log_.write(event)) {
    ++stats_.events_logged;
  } else {
    ++stats_.log_errors;
  }
}

void LatencyProbe::on_gloss(std::uint64_t id, std::string_view gloss, std::int64_t t_ns) {
  if (gpio_ != nullptr && gpio_->set_marker(true)) {
    pulse_end_ns_ = t_ns + config_.marker_pulse_ns;
  } else if (gpio_ != nullptr) {
    ++stats_.gpio_errors;
  }
  ProbeEvent e;
  e.kind = EventKind::gloss;
  e.t_ns = t_ns;
  e.id = id;
  e.set_gloss(gloss);
  log(e);
}

void LatencyProbe::on_plan(std::uint64_t id, std::int64_t t_ns) {
  ProbeEvent e;
  e.kind = EventKind::plan;
  e.t_ns = t_ns;
  e.id = id;
  log(e);
}

void LatencyProbe::on_frame_sampled(std::uint64_t id, std::int64_t t_ns) {
  ProbeEvent e;
  e.kind = EventKind::sample;
  e.t_ns = t_ns;
  e.id = id;
  log(e);
}

bool LatencyProbe::begin_frame(std::optional<std::uint64_t> sign_started) {
  begun_[1] = begun_[0];
  begun_[0] = Begun{};
  if (sign_started) {
    if (marker_left_ > 0) ++stats_.merged_markers;
    marker_left_ = config_.marker_frames;
    marker_id_ = *sign_started;
    begun_[0] = Begun{Marker::on, marker_id_};
    off_next_ = false;
  }
  if (marker_left_ > 0) {
    --marker_left_;
    off_next_ = marker_left_ == 0;
    return true;
  }
  if (off_next_) {
    begun_[0] = Begun{Marker::off, marker_id_};
    off_next_ = false;
  }
  return false;
}

void LatencyProbe::on_present(std::int64_t t_ns, PresentSource source, int frames_behind) {
  assert(frames_behind == 0 || frames_behind == 1);
  Begun& b = begun_[frames_behind == 1 ? 1 : 0];
  if (b.marker == Marker::none) return;
  ProbeEvent e;
  e.kind = EventKind::present;
  e.t_ns = t_ns;
  e.id = b.id;
  e.marker = b.marker;
  e.source = source;
  log(e);
  b.marker = Marker::none;
}

void LatencyProbe::poll(std::int64_t now_ns) {
  if (gpio_ == nullptr) return;
  if (pulse_end_ns_ >= 0 && now_ns >= pulse_end_ns_) {
    if (!gpio_->set_marker(false)) ++stats_.gpio_errors;
    pulse_end_ns_ = -1;
  }
  if (gpio_->event_fd() < 0) return;
  auto n = gpio_->read_events(edges_, 0);
  if (!n) {
    ++stats_.gpio_errors;
    return;
  }
  for (std::size_t i = 0; i < *n; ++i) {
    ProbeEvent e;
    e.kind = EventKind::photodiode;
    e.t_ns = edges_[i].timestamp_ns;
    e.edge = edges_[i].edge == platform::GpioEdge::rising ? Edge::rise : Edge::fall;
    log(e);
  }
}

}  // namespace signcom::latency
