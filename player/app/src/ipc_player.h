#pragma once
// signcom-player --socket PATH (issue 7, docs/player.md "Recognizer socket"): the socket server's
// Dispatcher over the planner, and the frame loop's CommandSource and frame observer.
//
// Threading: everything here runs on the frame thread. FrameLoop::step() calls poll() once per frame
// before evaluating; poll() runs ipc::Server::poll(0) (which calls the Dispatcher methods), the
// systemd watchdog, and decides whether a new timeline takes over at this frame (an interrupt, a
// cancel or replace of what plays, or the next queued utterance once the current one's last sign has
// ended). The Replanner then builds that timeline (allocates: only at a handover). observe() runs
// after each frame's present() and publishes sign-start / sign-end / utterance-done / underrun with
// shown_ns = CLOCK_MONOTONIC read right after present() returned (the swap for a renderer whose
// present() ends with a blocking swap; the end of the frame's work for --display none).
//
// Every handover starts the new timeline with a "hold" controller: the pose of the last frame shown
// (joint rotations, all parts but the face), full weight at the new timeline's t = 0 and fading out
// over kHandoverFade seconds while the new plan's first sign fades in (kFromRest) over it; so an
// interrupt, a cancel (blend to idle) or a queued utterance never jumps.

#include <cstdint>
#include <deque>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "signcom/anim/timeline.h"
#include "signcom/app/frame_loop.h"
#include "signcom/app/frame_sink.h"
#include "signcom/app/frame_times.h"
#include "signcom/app/options.h"
#include "signcom/app/player.h"
#include "signcom/ipc/dispatcher.h"
#include "signcom/ipc/server.h"
#include "signcom/ipc/systemd.h"
#include "signcom/plan/planner.h"
#include "signcom/stream/streamer.h"

namespace signcom::app {

// Seconds over which the held pose fades out at a handover.
inline constexpr double kHandoverFade = 0.3;
// Priority of the hold controller: above the idle layer (-100), below every sign layer.
inline constexpr int kHoldPriority = -50;
// Request lines per client handled by the poll at the start of a frame, just before sampling (the
// socket is served without this bound while the loop waits for the frame's deadline: a flooding
// client costs the frame itself at most this many lines).
inline constexpr std::size_t kFrameStartLinesPerClient = 4;
// Frames whose times `stats` reports (the last ones since its last reset).
inline constexpr std::size_t kFrameTimeWindow = 8192;
// Minimum seconds between two underrun events (frames are accumulated meanwhile).
inline constexpr double kUnderrunEventPeriod = 1.0;
// Seconds a socket session runs when --duration is not given (then exits 0; systemd restarts it).
inline constexpr double kSocketSessionSeconds = 86400.0;
// Camera presets accepted by `set camera` (those of --camera).
inline constexpr std::string_view kCameraPresets[] = {"upper_body", "face", "full_body"};

// Maps the socket's request to the planner's utterance, one clause, fields one to one: gloss,
// reverse, speed x speed_multiplier, repeat, location (a locus name through plan::locus_position, or
// metres in the avatar's frame, x to its right -> (-100x, 100y, 100z) cm in model space). Errors:
// not_found "unknown locus 'X'" (where "glosses[i].location").
Result<plan::Utterance> to_utterance(const ipc::SayRequest& request, double speed_multiplier);

class IpcPlayer final : public ipc::Dispatcher, public CommandSource {
 public:
  // `planner` and `timeline_options` must outlive this object; `streamer` may be null.
  IpcPlayer(const plan::Planner& planner, stream::Streamer* streamer, double fps);

  // Opens the server (socket activation when LISTEN_FDS names this process, else `path`).
  Result<void> open(const ipc::ServerConfig& config);
  ipc::Server* server() { return server_.get(); }

  // Installs poll(), the Replanner and observe() into `loop`; poll() stops it (FrameLoop::stop) after
  // SIGTERM or SIGINT.
  void attach(FrameLoop& loop);
  void set_camera(std::string camera) { camera_ = std::move(camera); }
  // On by default: an accepted utterance's first fragments are prefetched at once (prefetch_start).
  // Off only to measure or test what that prefetch buys.
  void set_prefetch_accepted(bool on) { prefetch_accepted_ = on; }

  // The render sink's camera: called with the preset on each successful `set camera` (none yet:
  // the value is stored and reported by `get`).
  void set_camera_hook(std::function<void(const std::string&)> hook) { camera_hook_ = std::move(hook); }

  // Dispatcher.
  Result<ipc::PlanSummary> say(const ipc::SayRequest& request) override;
  Result<ipc::PlanSummary> replace(ipc::UtteranceId utterance, const ipc::SayRequest& request) override;
  Result<std::vector<ipc::UtteranceId>> cancel(std::optional<ipc::UtteranceId> utterance) override;
  Result<std::vector<ipc::GlossCount>> list_glosses() override;
  Result<ipc::PropertyValue> get_property(ipc::Property property) override;
  Result<void> set_property(ipc::Property property, const ipc::PropertyValue& value) override;
  // The frame times since the last reset: frames, frame_ms_p50/p99/max (poll() at the start of the
  // frame to the return of present()), interval_ms_p50/p99/max (present to present), in JSON.
  Result<std::string> stats(bool reset) override;

  // Latency probe (probe_run.h): called inside say / replace with each planned utterance: its id,
  // plan, socket receipt and plan-ready times (CLOCK_MONOTONIC ns).
  using PlannedHook =
      std::function<void(ipc::UtteranceId, const plan::Plan&, std::int64_t received_ns, std::int64_t planned_ns)>;
  void set_planned_hook(PlannedHook hook) { planned_hook_ = std::move(hook); }
  struct SignRef {
    ipc::UtteranceId utterance = 0;
    std::size_t sign = 0;
  };
  // Before present (the probe's marker decision): the first sign whose sign-start observe() will
  // publish for the frame at timeline time `t`, if any. Changes nothing; allocation-free.
  std::optional<SignRef> sign_starting(double t) const;

  // CommandSource: serves the socket; true when a timeline must take over at this frame.
  bool poll(Command& out) override;
  // The timeline taking over (the Replanner).
  Result<anim::Timeline> handover();
  // After each frame's present(): events of that frame.
  void observe(const FrameOutput& frame);
  // The loop's idle wait (realtime): serves the socket until `deadline_ns` (CLOCK_MONOTONIC), so
  // that a request is answered, planned and its first fragments prefetched as soon as it arrives;
  // the timeline change itself still happens in the next frame's poll().
  void wait_until(std::int64_t deadline_ns);

 private:
  struct SignTimes {
    double visible = 0.0;  // timeline seconds: its controllers start taking weight after this
    double end = 0.0;      // its last trimmed frame is reached
  };
  struct Utterance {
    ipc::UtteranceId id = 0;
    plan::Plan plan;
    std::vector<SignTimes> times;
    std::int64_t received_ns = 0;
    std::int64_t planned_ns = 0;
    std::size_t next_start = 0;  // signs [0, next_start) had sign-start
    std::size_t next_end = 0;    // signs [0, next_end) had sign-end
    // Built when accepted (so that its first fragments can be prefetched at once); the handover
    // adds the hold and plays it.
    std::optional<anim::Timeline> timeline;
    bool prefetched_near = false;  // queued: prefetched again just before it takes over
  };

  Result<Utterance> make_utterance(const ipc::SayRequest& request);
  ipc::PlanSummary summary(const Utterance& u, std::int64_t expected_start_ns) const;
  // Seconds until the playing utterance's last sign ends, plus the pending ones (an estimate).
  double queued_seconds() const;
  void done(const Utterance& u, ipc::DoneReason reason);
  void publish_deferred();
  void emit_sign_events(Utterance& u, double t, std::int64_t shown_ns);
  // Asks the streamer for the fragments that `u`'s timeline samples in its first
  // TimelineOptions::prefetch_ahead seconds (what the timeline itself would ask at its first frame).
  void prefetch_start(const Utterance& u);
  // The sign event due at timeline time `t` after the events [0, start) / [0, end) (advancing that
  // counter), or none: one rule for observe() and sign_starting().
  static std::optional<ipc::EventKind> next_sign_event(const Utterance& u, double t, std::size_t& start,
                                                       std::size_t& end);

  const plan::Planner& planner_;
  stream::Streamer* streamer_;
  FrameLoop* loop_ = nullptr;
  bool ready_sent_ = false;
  bool prefetch_accepted_ = true;
  bool waits_seen_ = false;  // wait_until() has been called: the socket is served between frames
  double fps_;
  std::unique_ptr<ipc::Server> server_;
  ipc::Watchdog watchdog_;
  std::function<void(const std::string&)> camera_hook_;
  PlannedHook planned_hook_;

  ipc::UtteranceId next_id_ = 1;
  std::optional<Utterance> current_;  // on the loop's timeline
  std::deque<Utterance> pending_;
  std::optional<Utterance> next_;     // taking over at this frame (none with switch_: blend to idle)
  bool switch_ = false;               // a handover is due at this frame

  // utterance-done events raised inside Dispatcher calls, published after Server::poll() returned so
  // that they follow the request's reply.
  struct Deferred {
    ipc::UtteranceId id = 0;
    ipc::DoneReason reason = ipc::DoneReason::finished;
    std::int64_t received_ns = 0, planned_ns = 0;
  };
  std::vector<Deferred> deferred_;

  // The last frame shown.
  std::vector<glm::quat> last_rotations_;
  bool have_pose_ = false;
  double last_time_ = 0.0;
  std::int64_t last_shown_ns_ = 0;

  // Frame times (the last kFrameTimeWindow of them, milliseconds): work and present-to-present.
  std::int64_t frame_start_ns_ = 0;
  FrameTimes frame_ms_{kFrameTimeWindow}, interval_ms_{kFrameTimeWindow};

  // Streamer underrun counter at the last event, frames with underruns since.
  std::uint64_t stream_underruns_ = 0;
  std::uint32_t underrun_frames_ = 0;
  std::int64_t last_underrun_event_ns_ = 0;

  // Properties.
  double speed_ = 1.0;
  std::string camera_ = "upper_body";
  bool idle_ = true;
  bool gaze_ = true;
};

// --socket: installs SIGTERM / SIGINT handlers (the loop stops after the current frame) and ignores
// SIGPIPE, opens the server at options.socket (or the inherited socket), attaches it to `loop`.
// READY=1 goes to $NOTIFY_SOCKET at the first frame (after the loop's preroll).
Result<std::unique_ptr<IpcPlayer>> start_socket(const PlayerOptions& options, Session& session, FrameLoop& loop,
                                                std::ostream& log);

}  // namespace signcom::app
