#include "signcom/latency/marker_detector.h"

#include <algorithm>

namespace signcom::latency {

MarkerDetector::MarkerDetector(MarkerDetectorConfig config, std::int64_t frame_period_ns)
    : config_(config), period_ns_(frame_period_ns), measured_period_(frame_period_ns <= 0) {}

std::optional<MarkerDetection> MarkerDetector::feed(const platform::LumaFrame& frame) {
  if (frame.corrupt) return std::nullopt;
  const MarkerPatch& p = config_.patch;
  if (p.width == 0 || p.height == 0 || p.x >= frame.width || p.y >= frame.height ||
      p.width > frame.width - p.x || p.height > frame.height - p.y ||
      frame.luma.size() < std::size_t{frame.width} * frame.height) {
    return std::nullopt;
  }
  if (measured_period_ && have_last_t_ && frame.timestamp_ns > last_t_) {
    // The bound is the largest interval seen so far (a dropped frame widens it).
    period_ns_ = std::max(period_ns_, frame.timestamp_ns - last_t_);
  }
  last_t_ = frame.timestamp_ns;
  have_last_t_ = true;
  std::uint64_t sum = 0;
  for (std::uint32_t y = p.y; y < p.y + p.height; ++y) {
    const std::uint8_t* row = frame.luma.data() + std::size_t{y} * frame.width + p.x;
    for (std::uint32_t x = 0; x < p.width; ++x) sum += row[x];
  }
  last_mean_ = static_cast<double>(sum) / (static_cast<double>(p.width) * p.height);
  const bool lit_now = lit_ ? last_mean_ > config_.threshold - config_.hysteresis
                            : last_mean_ > config_.threshold + config_.hysteresis;
  if (!have_state_) {
    // The first frame sets the state without a detection: its transition time is unknown.
    have_state_ = true;
    lit_ = lit_now;
    return std::nullopt;
  }
  if (lit_now == lit_) return std::nullopt;
  lit_ = lit_now;
  const std::int64_t dropped_widening = period_ns_ * static_cast<std::int64_t>(frame.dropped);
  return MarkerDetection{frame.timestamp_ns, lit_ ? Edge::rise : Edge::fall, period_ns_ + dropped_widening,
                         last_mean_};
}

ProbeEvent MarkerDetector::to_event(const MarkerDetection& detection) {
  ProbeEvent e;
  e.kind = EventKind::camera;
  e.t_ns = detection.t_ns;
  e.edge = detection.edge;
  e.error_ns = detection.error_ns;
  return e;
}

}  // namespace signcom::latency
