#pragma once
// signcom-player --probe-log FILE (issue 8, docs/latency.md): the latency probe assembled from the
// options (the probe log, the GPIO marker and photodiode lines, a V4L2 camera watching the screen)
// and put between the frame loop and the real sink as a FrameSink, hooked into the recognizer socket
// (IpcPlayer) for each gloss's receipt and plan times.
//
// Per frame, on the frame thread, present() does, in order:
//   1. asks the socket which sign's sign-start this frame will publish (IpcPlayer::sign_starting),
//      BEFORE the frame is drawn; if one, logs "sample" with FrameOutput::sampled_ns;
//   2. LatencyProbe::begin_frame decides whether this frame draws the marker patch lit
//      (FrameOutput::marker, which the render sink reads);
//   3. the real sink's present() (draw, swap or page flip);
//   4. logs "present" with the sink's stamp (RenderSink::last_present: the swap's return, the page
//      flip's event time, or for headless the return of present() after glFinish) or, without one,
//      CLOCK_MONOTONIC read right after present() returned;
//   5. LatencyProbe::poll: ends the GPIO marker pulse and drains the photodiode line's kernel FIFO;
//   6. dequeues every camera frame ready (never waiting) into the marker detector and logs its
//      detections.
// Nothing here allocates per frame.

#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "signcom/app/frame_sink.h"
#include "signcom/app/options.h"
#include "signcom/core/error.h"
#include "signcom/latency/marker_detector.h"
#include "signcom/latency/probe.h"
#include "signcom/latency/probe_log.h"
#include "signcom/platform/camera.h"
#include "signcom/platform/gpio.h"

namespace signcom::app {

class IpcPlayer;

// Camera frames handed to the marker detector per rendered frame at most (the rest wait in the
// driver's queue for the next frame).
inline constexpr int kProbeCameraFramesPerFrame = 8;

class ProbeRun final : public FrameSink {
 public:
  // Opens the log (truncating it), the GPIO lines (when --gpio-marker-line or
  // --gpio-photodiode-line is given) and the camera (--probe-camera). `inner` must outlive this.
  // Errors: the log not writable (io), GPIO or camera errors as open_gpio / open_v4l2_camera give
  // them, --probe-log without --socket (bad_value: glosses come from the socket).
  static Result<std::unique_ptr<ProbeRun>> open(const PlayerOptions& options, FrameSink& inner,
                                                std::ostream& log);

  // Hooks the probe into the socket: each planned utterance's signs get probe gloss ids 1, 2, ... in
  // order of receipt; its receipt and plan times are logged ("gloss", "plan") and the GPIO marker
  // pulse is raised. `ipc` must outlive this.
  void attach(IpcPlayer& ipc);

  void present(const FrameOutput& frame) override;
  PresentStamp last_present() const override { return inner_.last_present(); }

  // One line for the console: events logged, GPIO edges, camera detections, errors.
  std::string summary() const;
  const latency::ProbeStats& stats() const { return probe_->stats(); }

 private:
  ProbeRun(latency::ProbeLog log, FrameSink& inner) : log_(std::move(log)), inner_(inner) {}
  void on_planned(std::uint64_t utterance, const plan::Plan& plan, std::int64_t received_ns,
                  std::int64_t planned_ns);
  std::optional<std::uint64_t> probe_id(std::uint64_t utterance, std::size_t sign) const;
  void drain_camera();

  latency::ProbeLog log_;
  FrameSink& inner_;
  IpcPlayer* ipc_ = nullptr;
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
