#pragma once
// The player's side of a latency measurement. The player calls, on its own clock
// (platform::monotonic_ns) and from its frame loop thread:
//
//   on_gloss(id, gloss, t)     when a gloss is read from the socket (t: receipt); raises the marker
//                              GPIO line (lowered by poll() after the pulse width)
//   on_plan(id, t)             when the plan for that gloss is ready
//   begin_frame(sign_started)  once per frame after sampling, before drawing; `sign_started` is the
//                              gloss id whose sign's first frame was sampled in this frame (or none);
//                              returns whether to draw the marker patch in this frame
//   on_frame_sampled(id, t)    is called by begin_frame's caller with the sampling time of that frame
//   on_present(t, source, k)   after a present (t: page-flip event time, or the return from
//                              eglSwapBuffers) for the frame begun k frames before the last one
//                              (k: the display's FrameTiming::frames_behind, 0 or 1)
//   poll(now)                  once per frame (or when gpio()->event_fd() is readable): ends the
//                              marker pulse and logs every queued photodiode edge
//
// Nothing here allocates after construction.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "signcom/latency/probe_log.h"
#include "signcom/platform/gpio.h"

namespace signcom::latency {

struct ProbeConfig {
  int marker_frames = 3;                     // frames the marker patch stays drawn at each sign start
  std::int64_t marker_pulse_ns = 2'000'000;  // width of the GPIO marker pulse raised at gloss receipt
};

struct ProbeStats {
  std::uint64_t events_logged = 0;
  std::uint64_t log_errors = 0;
  std::uint64_t gpio_errors = 0;
  std::uint64_t merged_markers = 0;  // a sign started while the marker was still drawn
};

class LatencyProbe {
 public:
  // `log` must outlive the probe; `gpio` may be null (no GPIO lines) and must outlive it too.
  LatencyProbe(ProbeLog& log, platform::Gpio* gpio, ProbeConfig config = {});

  void on_gloss(std::uint64_t id, std::string_view gloss, std::int64_t t_ns);
  void on_plan(std::uint64_t id, std::int64_t t_ns);
  void on_frame_sampled(std::uint64_t id, std::int64_t t_ns);
  // Returns whether this frame draws the marker patch.
  bool begin_frame(std::optional<std::uint64_t> sign_started);
  // `frames_behind` (0 or 1): the stamp is that of the frame begun this many frames before the last.
  void on_present(std::int64_t t_ns, PresentSource source, int frames_behind = 0);
  void poll(std::int64_t now_ns);
  // Logs a camera detection or any other event made elsewhere.
  void log(const ProbeEvent& event);

  const ProbeStats& stats() const { return stats_; }

 private:
  ProbeLog& log_;
  platform::Gpio* gpio_;
  ProbeConfig config_;
  ProbeStats stats_;
  std::int64_t pulse_end_ns_ = -1;  // -1: the marker line is low
  int marker_left_ = 0;             // frames still to draw with the marker
  std::uint64_t marker_id_ = 0;
  bool off_next_ = false;  // the next frame is the first without the marker
  struct Begun {
    Marker marker = Marker::none;  // what the frame means for the log
    std::uint64_t id = 0;
  };
  std::array<Begun, 2> begun_{};  // [0]: the frame begun last, [1]: the one before
  std::array<platform::GpioEdgeEvent, 64> edges_{};
};

}  // namespace signcom::latency
