#pragma once
// signcom-player --probe-log FILE (docs/latency.md): the latency probe assembled from the options
// (the probe log, the GPIO marker and photodiode lines, a V4L2 camera watching the screen). The
// frame loop (frame_loop.h) calls it at three points, on the frame thread:
//   - on_accepted(), for each utterance the Director accepted: its glosses' receipt and plan times
//     are logged ("gloss", "plan") and the GPIO marker pulse is raised;
//   - before_present(), with the sign whose sign-start the frame will publish (from
//     Director::sign_starting, asked BEFORE the frame is drawn): logs "sample" with
//     FrameOutput::sampled_ns, and returns whether this frame draws the marker patch lit
//     (LatencyProbe::begin_frame; FrameOutput::marker, which the render sink reads);
//   - after_present(), with the sink's stamp (FrameSink::last_present: the swap's return, the page
//     flip's event time, or for headless the return of present() after glFinish) or, without one,
//     CLOCK_MONOTONIC read right after present() returned: logs "present", ends the GPIO marker
//     pulse, drains the photodiode line's kernel FIFO and dequeues every camera frame ready (never
//     waiting) into the marker detector, logging its detections.
// Nothing here allocates per frame.

#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "signcom/app/frame_sink.h"
#include "signcom/app/options.h"
#include "signcom/core/error.h"
#include "signcom/ipc/protocol.h"
#include "signcom/latency/marker_detector.h"
#include "signcom/latency/probe.h"
#include "signcom/latency/probe_log.h"
#include "signcom/platform/camera.h"
#include "signcom/platform/gpio.h"

namespace signcom::app {

// Camera frames handed to the marker detector per rendered frame at most (the rest wait in the
// driver's queue for the next frame).
inline constexpr int kProbeCameraFramesPerFrame = 8;

class ProbeRun {
 public:
  // Opens the log (truncating it), the GPIO lines (when --gpio-marker-line or
  // --gpio-photodiode-line is given) and the camera (--probe-camera). Errors: the log not writable
  // (io), GPIO or camera errors as open_gpio / open_v4l2_camera give them, --probe-log without
  // --socket (bad_value: glosses come from the socket).
  static Result<std::unique_ptr<ProbeRun>> open(const PlayerOptions& options, std::ostream& log);

  // An accepted utterance: its signs get probe gloss ids 1, 2, ... in order of receipt.
  void on_accepted(const ipc::PlanSummary& plan, std::int64_t received_ns);
  // Before the frame is drawn; `starting` is the sign whose sign-start the frame will publish.
  // Returns whether the frame draws the marker patch lit.
  bool before_present(const FrameOutput& frame,
                      std::optional<std::pair<std::uint64_t, std::size_t>> starting);
  // After the frame was presented: `stamp` as the sink gives it, `returned_ns` read when present()
  // returned.
  void after_present(const PresentStamp& stamp, std::int64_t returned_ns);

  // One line for the console: events logged, GPIO edges, camera detections, errors.
  std::string summary() const;
  const latency::ProbeStats& stats() const { return probe_->stats(); }

 private:
  explicit ProbeRun(latency::ProbeLog log) : log_(std::move(log)) {}
  std::optional<std::uint64_t> probe_id(std::uint64_t utterance, std::size_t sign) const;
  void drain_camera();

  latency::ProbeLog log_;
  std::unique_ptr<platform::Gpio> gpio_;
  std::optional<latency::LatencyProbe> probe_;
  std::unique_ptr<platform::Camera> camera_;
  std::optional<latency::MarkerDetector> detector_;
  std::uint64_t camera_frames_ = 0, camera_detections_ = 0, camera_errors_ = 0;
  // Utterance id -> the probe id of its first sign, for the last kUtterances utterances planned.
  static constexpr std::size_t kUtterances = 64;
  struct UtteranceIds {
    std::uint64_t utterance = 0;
    std::uint64_t first = 0;
    std::size_t signs = 0;
  };
  std::array<UtteranceIds, kUtterances> ids_{};
  std::size_t ids_next_ = 0;
  std::uint64_t next_probe_id_ = 1;
};

}  // namespace signcom::app
