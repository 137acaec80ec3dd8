#include "probe_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "signcom/platform/clock.h"

namespace signcom::app {

Result<std::unique_ptr<ProbeRun>> ProbeRun::open(const PlayerOptions& options, std::ostream& log) {
  if (!options.socket)
    return fail(ErrorCode::bad_value, "--probe-log",
                "the probe measures glosses said over the socket: expected --socket PATH with --probe-log");
  auto file = latency::ProbeLog::create(options.probe_log, platform::monotonic_ns());
  if (!file) return std::unexpected(file.error());
  auto run = std::unique_ptr<ProbeRun>(new ProbeRun(std::move(*file)));
  if (options.gpio_marker_line >= 0 || options.gpio_photodiode_line >= 0) {
    platform::GpioConfig gc;
    gc.chip = options.gpio_chip;
    gc.marker_line = options.gpio_marker_line;
    gc.photodiode_line = options.gpio_photodiode_line;
    gc.photodiode_active_low = options.gpio_photodiode_active_low;
    auto gpio = platform::open_gpio(gc);
    if (!gpio) return std::unexpected(gpio.error());
    run->gpio_ = std::move(*gpio);
  }
  latency::ProbeConfig pc;
  pc.marker_frames = options.marker_frames;
  pc.marker_pulse_ns = static_cast<std::int64_t>(options.gpio_pulse_us) * 1000;
  run->probe_.emplace(run->log_, run->gpio_.get(), pc);
  if (!options.probe_camera.empty()) {
    platform::CameraConfig cc;
    cc.device = options.probe_camera;
    auto camera = platform::open_v4l2_camera(cc);
    if (!camera) return std::unexpected(camera.error());
    run->camera_ = std::move(*camera);
    const platform::CameraFormat f = run->camera_->format();
    // The camera is assumed to frame the screen exactly: the marker rectangle scales from screen to
    // camera pixels (docs/latency.md "Camera").
    const double sx = static_cast<double>(f.width) / std::max(1, options.width);
    const double sy = static_cast<double>(f.height) / std::max(1, options.height);
    latency::MarkerDetectorConfig dc;
    const auto& r = options.marker_rect;
    auto scaled = [](int v, double s) {
      return static_cast<std::uint32_t>(std::max(0L, std::lround(v * s)));
    };
    dc.patch.x = scaled(r[0], sx);
    dc.patch.y = scaled(r[1], sy);
    dc.patch.width = std::max<std::uint32_t>(1, scaled(r[2], sx));
    dc.patch.height = std::max<std::uint32_t>(1, scaled(r[3], sy));
    run->detector_.emplace(dc, f.frame_period_ns);
    log << "signcom-player: probe camera " << options.probe_camera << ": " << f.width << "x" << f.height
        << " " << platform::to_string(f.format) << ", marker patch " << dc.patch.width << "x"
        << dc.patch.height << " at " << dc.patch.x << "," << dc.patch.y << '\n';
  }
  if (options.display == "none")
    log << "signcom-player: warning: --probe-log with --display none draws no marker patch: the "
           "photodiode and camera stages stay empty\n";
  log << "signcom-player: latency probe log " << options.probe_log
      << (run->gpio_ ? ", GPIO " + options.gpio_chip : std::string()) << '\n';
  return run;
}

void ProbeRun::on_accepted(const ipc::PlanSummary& plan, std::int64_t received_ns) {
  UtteranceIds& slot = ids_[ids_next_ % kUtterances];
  ++ids_next_;
  slot = UtteranceIds{plan.utterance, next_probe_id_, plan.signs.size()};
  for (std::size_t i = 0; i < plan.signs.size(); ++i) {
    const std::uint64_t id = next_probe_id_++;
    probe_->on_gloss(id, plan.signs[i].gloss, received_ns);
    probe_->on_plan(id, plan.planned_ns);
  }
}

std::optional<std::uint64_t> ProbeRun::probe_id(std::uint64_t utterance, std::size_t sign) const {
  for (const UtteranceIds& u : ids_)
    if (u.utterance == utterance && u.signs > sign) return u.first + sign;
  return std::nullopt;
}

bool ProbeRun::before_present(const FrameOutput& frame,
                              std::optional<std::pair<std::uint64_t, std::size_t>> starting) {
  std::optional<std::uint64_t> started;
  if (starting) started = probe_id(starting->first, starting->second);
  if (started) probe_->on_frame_sampled(*started, frame.sampled_ns);
  return probe_->begin_frame(started);
}

void ProbeRun::after_present(const PresentStamp& stamp, std::int64_t returned_ns) {
  probe_->on_present(stamp.ns != 0 ? stamp.ns : returned_ns,
                     stamp.page_flip ? latency::PresentSource::flip : latency::PresentSource::swap,
                     std::clamp(stamp.frames_behind, 0, 1));
  probe_->poll(platform::monotonic_ns());
  if (camera_) drain_camera();
}

void ProbeRun::drain_camera() {
  for (int k = 0; k < kProbeCameraFramesPerFrame; ++k) {
    auto f = camera_->capture(0);
    if (!f) {
      ++camera_errors_;
      return;
    }
    if (!*f) return;
    ++camera_frames_;
    if (const auto d = detector_->feed(**f)) {
      ++camera_detections_;
      probe_->log(latency::MarkerDetector::to_event(*d));
    }
  }
}

std::string ProbeRun::summary() const {
  const latency::ProbeStats& s = probe_->stats();
  const platform::GpioStats g = gpio_ ? gpio_->stats() : platform::GpioStats{};
  using ull = unsigned long long;
  char line[400];
  std::snprintf(line, sizeof line,
                "signcom-player: latency probe: %llu events logged (%llu log errors), GPIO %llu edges, "
                "%llu pulses, %llu errors, %llu full FIFO reads; camera %llu frames, %llu detections, "
                "%llu errors; %llu merged markers",
                static_cast<ull>(s.events_logged), static_cast<ull>(s.log_errors), static_cast<ull>(g.events),
                static_cast<ull>(g.marker_pulses), static_cast<ull>(s.gpio_errors),
                static_cast<ull>(g.full_reads), static_cast<ull>(camera_frames_),
                static_cast<ull>(camera_detections_), static_cast<ull>(camera_errors_),
                static_cast<ull>(s.merged_markers));
  return line;
}

}  // namespace signcom::app
