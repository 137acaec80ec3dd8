#pragma once
// The Director decides what the player says and when: the utterance queue, interrupts, cancels and
// replacements, the pose handed over from one timeline to the next, the properties (speed, camera,
// idle, gaze) and the sign and utterance events. It does no I/O, draws nothing and owns no thread:
// the caller hands it parsed requests and the frame clock, and carries out what it returns, in the
// order it returns it (replies, events, prefetch ranges, "this timeline takes over at this frame").
//
// One frame, as the player's frame loop drives it (docs/architecture.md "One frame"):
//   handle() for every request that arrived  -> replies, accepted events, prefetch ranges
//   begin_frame()                            -> the timeline that takes over at this frame, if any
//   ... the timeline is evaluated and the frame is shown ...
//   frame_shown() with the pose shown        -> sign-start, sign-end, utterance-done, underrun
//
// States of one utterance: pending (queued behind what plays) -> taking over (begin_frame hands
// its timeline out) -> playing -> done (finished, cancelled or replaced). At most one utterance
// plays; an interrupt, a cancel or a replace of what plays, or the end of what plays while one is
// pending, makes the next begin_frame() hand over a new timeline.
//
// Every handover starts the new timeline with a "hold" controller: the pose of the last frame
// shown (joint rotations, all parts but the face), full weight at the new timeline's t = 0 and
// fading out over kHandoverFade seconds while the new plan's first sign fades in over it; so an
// interrupt, a cancel (blend to idle) or a queued utterance never jumps.
//
// Allocation: handle() and begin_frame() with a handover allocate (planning, timelines, events);
// begin_frame() without one and frame_shown() without an event allocate nothing.

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "signcom/anim/timeline.h"
#include "signcom/core/body_part.h"
#include "signcom/core/error.h"
#include "signcom/ipc/protocol.h"
#include "signcom/ipc/server.h"
#include "signcom/plan/planner.h"

namespace signcom::director {

// Seconds over which the held pose fades out at a handover.
inline constexpr double kHandoverFade = 0.3;
// Priority of the hold controller: above the idle layer (-100), below every sign layer.
inline constexpr int kHoldPriority = -50;
// Minimum seconds between two underrun events (frames are counted meanwhile).
inline constexpr double kUnderrunEventPeriod = 1.0;
// Camera presets accepted by `set camera` (those of --camera).
inline constexpr std::string_view kCameraPresets[] = {"upper_body", "face", "full_body"};

enum class Gaze : std::uint8_t {
  generated,  // the gaze model: eyes follow the hands and return to the viewer (anim/gaze_job.h)
  viewer,     // the eyes look at the viewer
  off,        // the eyes keep the recorded pose
};

// The socket's properties.
struct Settings {
  double speed = 1.0;  // multiplies every sign's speed of the utterances planned after it is set
  std::string camera = "upper_body";
  bool idle = true;  // the idle layer's ambient motion (breathing, sway, blinks)
  Gaze gaze = Gaze::generated;
};

// An event to publish. It owns its strings; view() gives the ipc::Event that Server::publish reads.
struct Event {
  ipc::EventKind kind = ipc::EventKind::error;
  ipc::UtteranceId utterance = 0;
  std::int32_t sign_index = -1;
  std::string gloss;
  ipc::DoneReason reason = ipc::DoneReason::finished;
  std::int64_t received_ns = 0, planned_ns = 0, shown_ns = 0;
  std::uint32_t count = 0;
  std::string message;

  ipc::Event view() const;
};

// The reply to one request: `data` (JSON text) on success, else `error`.
struct Reply {
  ipc::ClientId client = 0;
  std::optional<std::int64_t> request_id;
  std::string data;
  std::optional<Error> error;
};

// A say / replace was planned: the `accepted` event, and what the latency probe logs.
struct Accepted {
  ipc::PlanSummary plan;
  std::int64_t received_ns = 0;
  std::optional<std::int64_t> request_id;
};

// Motion an accepted utterance samples first: the caller asks the streamer for it at once.
struct Prefetch {
  std::uint32_t sequence = 0;
  std::uint32_t frame_in = 0, frame_out = 0;
  PartMask parts = 0;
};

// A property changed; the caller applies Director::settings() (camera to the renderer, idle and
// gaze to the playing timeline).
struct SettingChanged {
  ipc::Property property = ipc::Property::speed;
};

using Output = std::variant<Reply, Accepted, Event, Prefetch, SettingChanged>;

// Seconds -> nanoseconds, rounded.
std::int64_t to_ns(double seconds);

// Maps the socket's request to the planner's utterance, one clause, fields one to one: gloss,
// reverse, speed x speed_multiplier, repeat, location (a locus name through plan::locus_position, or
// metres in the avatar's frame, x to its right -> (-100x, 100y, 100z) cm in model space). Errors:
// not_found "unknown locus 'X'" (where "glosses[i].location").
Result<plan::Utterance> to_utterance(const ipc::SayRequest& request, double speed_multiplier);

struct DirectorConfig {
  double fps = 60.0;
  Settings settings;
  // Reads CLOCK_MONOTONIC nanoseconds (the plan-ready time of each utterance); tests give a fake.
  std::int64_t (*clock)() = nullptr;
  // An accepted utterance's first fragments are prefetched at once (Prefetch outputs). Off only to
  // measure or test what that prefetch buys.
  bool prefetch_accepted = true;
};

// What the caller tells frame_shown() about the frame it showed.
struct ShownFrame {
  double time = 0.0;                     // timeline seconds of the frame (the timeline handed over last)
  std::int64_t shown_ns = 0;             // CLOCK_MONOTONIC when it was shown
  std::span<const glm::quat> rotations;  // its local joint rotations (the next handover's hold)
  std::uint64_t stream_underruns = 0;    // the streamer's underrun counter after the frame
};

class Director {
 public:
  // `planner` must outlive the director. config.clock must be set.
  Director(const plan::Planner& planner, DirectorConfig config);

  // Answers one request: say, replace, cancel, list_glosses, get and set. Returns false, and does
  // nothing, for a request it does not answer (stats, and those the server answers itself).
  bool handle(const ipc::Incoming& request, std::vector<Output>& out);

  // Start of a frame: the timeline that takes over at this frame (its t = 0 is the previous frame,
  // whose pose its hold keeps), or none. A timeline that cannot be built ends its utterance with an
  // error event and none is returned.
  std::optional<anim::Timeline> begin_frame(std::vector<Output>& out);

  // After the frame was shown: the events it completes.
  void frame_shown(const ShownFrame& frame, std::vector<Output>& out);

  struct SignRef {
    ipc::UtteranceId utterance = 0;
    std::size_t sign = 0;
  };
  // Before the frame at timeline time `t` is shown: the first sign whose sign-start frame_shown()
  // will publish for it, if any (the latency probe's marker decision). Changes nothing.
  std::optional<SignRef> sign_starting(double t) const;

  const Settings& settings() const { return settings_; }
  // True while an utterance plays, is taking over or is pending.
  bool busy() const { return current_ || (handover_ && handover_->to) || !pending_.empty(); }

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
    // adds the hold and hands it out.
    std::optional<anim::Timeline> timeline;
    bool prefetched_near = false;  // queued: prefetched again just before it takes over
  };

  // requests.cpp
  Result<Utterance> make_utterance(const ipc::SayRequest& request);
  ipc::PlanSummary summary(const Utterance& u, std::int64_t expected_start_ns) const;
  double queued_seconds() const;
  Result<ipc::PlanSummary> say(const ipc::SayRequest& request, std::vector<Output>& out);
  Result<ipc::PlanSummary> replace(ipc::UtteranceId utterance, const ipc::SayRequest& request,
                                   std::vector<Output>& out);
  Result<std::vector<ipc::UtteranceId>> cancel(std::optional<ipc::UtteranceId> utterance,
                                               std::vector<Output>& out);
  Result<ipc::PropertyValue> get_property(ipc::Property property) const;
  Result<void> set_property(ipc::Property property, const ipc::PropertyValue& value);
  void prefetch_start(const Utterance& u, std::vector<Output>& out) const;
  // director.cpp
  void done(const Utterance& u, ipc::DoneReason reason, std::vector<Output>& out) const;
  Result<anim::Timeline> handover_timeline(std::optional<Utterance>& to);
  // sign_events.cpp: the sign event due at timeline time `t` after the events [0, start) /
  // [0, end) (advancing that counter), or none: one rule for frame_shown() and sign_starting().
  static std::optional<ipc::EventKind> next_sign_event(const Utterance& u, double t, std::size_t& start,
                                                       std::size_t& end);
  void emit_sign_events(Utterance& u, double t, std::int64_t shown_ns, std::vector<Output>& out) const;

  const plan::Planner& planner_;
  DirectorConfig config_;
  Settings settings_;

  ipc::UtteranceId next_id_ = 1;
  // A handover due at the next begin_frame(): to `to`, or to the idle timeline when it is empty.
  struct Handover {
    std::optional<Utterance> to;
  };
  std::optional<Utterance> current_;  // plays on the timeline handed out last
  std::deque<Utterance> pending_;     // queued behind it, in order
  std::optional<Handover> handover_;

  // The last frame shown.
  std::vector<glm::quat> last_rotations_;
  bool have_pose_ = false;
  double last_time_ = 0.0;
  std::int64_t last_shown_ns_ = 0;

  // Streamer underrun counter at the last frame, frames with underruns since the last event.
  std::optional<std::uint64_t> stream_underruns_;
  std::uint32_t underrun_frames_ = 0;
  std::int64_t last_underrun_event_ns_ = 0;
};

}  // namespace signcom::director
