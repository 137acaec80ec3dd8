#pragma once
// The frame loop: one frame of signcom-player, top to bottom, in FrameLoop::step():
//
//   1. requests   the socket's queued requests go to the Director (or to the server, or the loop's
//                 `stats`); the Director's replies, events and prefetch ranges are carried out
//   2. director   Director::begin_frame: the timeline that takes over at this frame, if any
//   3. timeline   Timeline::evaluate at this frame's time (sample, blend, IK, gaze)
//   4. face       the face model's blendshape weights from the frame's markers (FaceJob)
//   5. present    the sink: retarget, draw, present (FrameSink::present)
//   6. observe    the latency probe, the frame times, the watchdog
//   7. publish    Director::frame_shown: sign-start, sign-end, utterance-done, underrun
//   8. pace       realtime: serve the socket until the next frame's deadline; simulated clock:
//                 wait until the streamer has handled this frame's prefetch requests
//
// Frames run at 1/fps steps of timeline time, paced by CLOCK_MONOTONIC (realtime) or as fast as
// possible on a simulated clock (the streamer then gets, after each frame, the share of a real
// frame period it would have had). Before the first frame, preroll() evaluates t = 0 once (sizing
// the timeline's buffers) and waits for the streamer to be idle. Without a socket, step()
// allocates nothing after the first frame; with one, only requests and events allocate.

#include <csignal>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "signcom/anim/timeline.h"
#include "signcom/app/frame_sink.h"
#include "signcom/app/frame_times.h"
#include "signcom/core/error.h"
#include "signcom/director/director.h"
#include "signcom/stream/streamer.h"

namespace signcom::ipc {
class Server;
struct Incoming;
class Watchdog;
}  // namespace signcom::ipc
namespace signcom::face {
class FaceJob;
}  // namespace signcom::face

namespace signcom::app {

class ProbeRun;
class FrameWatchdog;

struct FrameLoopConfig {
  double fps = 60.0;
  double duration = 1.0;  // seconds of timeline time; frames = floor(duration x fps) + 1
  bool realtime = false;
};

// Request lines per client handled at the start of a realtime frame, just before sampling (the
// socket is served without this bound while the loop waits for the frame's deadline: a flooding
// client costs the frame itself at most this many lines).
inline constexpr std::size_t kFrameStartLinesPerClient = 4;
// Frames whose times the `stats` request reports (the last ones since its last reset).
inline constexpr std::size_t kFrameTimeWindow = 8192;

// The parts of a frame besides the timeline and the sink; every one may be null. They must outlive
// the loop.
struct FrameParts {
  ipc::Server* server = nullptr;           // --socket: the recognizer socket
  director::Director* director = nullptr;  // --socket: the utterances it asks for (set with server)
  ipc::Watchdog* systemd = nullptr;        // --socket: WATCHDOG=1 where systemd asks for it
  face::FaceJob* face = nullptr;           // the pack's face model
  ProbeRun* probe = nullptr;               // --probe-log
  FrameWatchdog* watchdog = nullptr;       // --watchdog-timeout
  // Set by SIGTERM / SIGINT: the loop ends after the current frame.
  const volatile std::sig_atomic_t* stop_flag = nullptr;
};

struct LoopStats {
  std::uint64_t frames = 0;
  std::uint64_t underruns = 0;         // controller samples that found data missing (Timeline)
  std::uint64_t stream_underruns = 0;  // streamer sample calls that found a fragment not decoded
  std::uint64_t damaged = 0;           // fragments the streamer found damaged
  std::uint64_t late_frames = 0;       // realtime: frames that ended after their deadline
  double anim_us_p50 = 0.0;            // Timeline::evaluate per frame, microseconds (percentiles over
                                       // the last FrameTimes::kWindow frames; max over all)
  double anim_us_p99 = 0.0;
  double anim_us_max = 0.0;
  double face_us_p50 = 0.0;  // the face job per frame, microseconds (0 without a face model)
  double face_us_p99 = 0.0;
  std::uint64_t commands = 0;  // timelines handed over by the Director
  // Rendering (display other than none; filled from RenderSink::stats, render_sink.h): wall time
  // of FrameSink::present per frame (draw, read-back, swap / flip), its part outside the GL driver,
  // and the interval between successive present timestamps (FrameTiming::present_ns).
  std::uint64_t rendered_frames = 0;
  double frame_ms_p50 = 0.0;
  double frame_ms_p99 = 0.0;
  double frame_ms_max = 0.0;
  double render_cpu_us_p50 = 0.0;
  double render_cpu_us_p99 = 0.0;
  double present_interval_ms_p50 = 0.0;
  double present_interval_ms_p99 = 0.0;
};

class FrameLoop {
 public:
  // `timeline`, `sink` and `streamer` (may be null: the timeline's source is then whatever it was
  // given) must outlive the loop.
  FrameLoop(anim::Timeline& timeline, FrameSink& sink, stream::Streamer* streamer, FrameLoopConfig config,
            FrameParts parts = {});

  // Evaluates t = 0 once and waits (at most `timeout_ms`) for the streamer to be idle.
  void preroll(int timeout_ms = 5000);
  // One frame (the steps above); false once the duration is over.
  bool step();
  // preroll() then step() until done; returns the statistics.
  LoopStats run();
  LoopStats stats();
  // Ends the run after the current frame (step() then returns false).
  void stop() { frame_total_ = std::min(frame_total_, frame_ + 1); }

  // What step 1 does with one request: the Director's answer carried out (the reply and events go
  // to FrameParts::server when there is one, the prefetch ranges to the streamer). In-process tests
  // hand requests in here.
  void handle_request(const ipc::Incoming& request);

  std::uint64_t frame() const { return frame_; }
  std::uint64_t frame_count() const { return frame_total_; }
  // The timeline the loop evaluates now (the Director's last handover, or the one it was given).
  const anim::Timeline& timeline() const { return *timeline_; }

 private:
  void run_face_job(FrameOutput& out);
  void serve_requests();
  void carry_out();
  void install(anim::Timeline timeline, double t_abs);
  void apply_settings(bool immediate);
  void pace();
  std::string player_stats_json(bool reset);

  anim::Timeline* timeline_;
  FrameSink& sink_;
  stream::Streamer* streamer_;
  FrameLoopConfig config_;
  FrameParts parts_;
  std::optional<anim::Timeline> replaced_;  // owns a timeline the Director handed over
  std::vector<director::Output> outputs_;   // the Director's, carried out and cleared at once
  double time_origin_ = 0.0;
  std::uint64_t frame_ = 0, frame_total_ = 0, command_count_ = 0, late_ = 0;
  std::int64_t start_ns_ = 0;
  std::uint64_t preroll_underruns_ = 0;
  std::uint64_t preroll_stream_underruns_ = 0;
  bool ready_sent_ = false;      // READY=1 went to systemd (at the first frame)
  bool waits_seen_ = false;      // the socket is served between frames (realtime)
  bool watchdog_armed_ = false;  // the first present() returned (it is not watched)
  std::vector<glm::quat> rot_;
  std::vector<glm::vec3> trans_;
  std::vector<glm::vec3> markers_;
  std::vector<std::uint8_t> valid_;
  std::vector<float> face_weights_;
  // Per frame, microseconds: the last FrameTimes::kWindow frames (frame_times.h).
  std::optional<FrameTimes> anim_us_, face_us_;
  // The `stats` request's frame times (milliseconds): the start of the frame to the return of
  // present, and present to present; the last kFrameTimeWindow since its last reset.
  FrameTimes frame_ms_{kFrameTimeWindow}, interval_ms_{kFrameTimeWindow};
  std::int64_t last_shown_ns_ = 0;
};

}  // namespace signcom::app
