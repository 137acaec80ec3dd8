#pragma once
// Detects the marker flash in camera frames: the mean luminance of a configured patch crossing a
// threshold, with hysteresis. A detection is stamped with the frame that first shows the new state,
// so the true transition lies within one frame period before it: that period is its error bound
// (plus the exposure time for stamps taken at the start of exposure, which docs/latency.md covers).

#include <cstdint>
#include <optional>

#include "signcom/latency/probe_log.h"
#include "signcom/platform/camera.h"

namespace signcom::latency {

struct MarkerPatch {
  std::uint32_t x = 0;  // in camera pixels
  std::uint32_t y = 0;
  std::uint32_t width = 16;
  std::uint32_t height = 16;
};

struct MarkerDetectorConfig {
  MarkerPatch patch;
  double threshold = 128.0;  // mean luminance (0..255) that separates dark from lit
  double hysteresis = 8.0;   // lit above threshold + h, dark below threshold - h
};

struct MarkerDetection {
  std::int64_t t_ns = 0;  // the timestamp of the first frame in the new state
  Edge edge = Edge::rise;
  std::int64_t error_ns = 0;  // one frame period
  double mean = 0.0;          // the patch's mean luminance in that frame
};

class MarkerDetector {
 public:
  // `frame_period_ns` is the camera's (CameraFormat::frame_period_ns); when 0 it is measured from
  // successive frame stamps.
  MarkerDetector(MarkerDetectorConfig config, std::int64_t frame_period_ns);

  // Feeds one frame; returns a detection when the patch changed state. Corrupt frames and frames
  // too small for the patch are ignored. Allocation-free.
  std::optional<MarkerDetection> feed(const platform::LumaFrame& frame);

  // The mean luminance of the patch in the last frame fed.
  double last_mean() const { return last_mean_; }

  // A detection as a probe log event.
  static ProbeEvent to_event(const MarkerDetection& detection);

 private:
  MarkerDetectorConfig config_;
  std::int64_t period_ns_;
  bool measured_period_;
  bool lit_ = false;
  bool have_state_ = false;
  std::int64_t last_t_ = 0;
  bool have_last_t_ = false;
  double last_mean_ = 0.0;
};

}  // namespace signcom::latency
