#pragma once
// The recognizer socket's messages (docs/protocol.md) as typed values, and their wire form: one JSON
// object per line. parse_request() is safe on arbitrary bytes (invalid JSON, invalid UTF-8, NUL bytes,
// deep nesting, wrong types): it returns an Error naming the field and what was expected, never throws
// and never recurses on the input's depth. The encoders write one line each (ending in '\n').

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::ipc {

// Utterances are numbered by the dispatcher; 0 is never a valid id.
using UtteranceId = std::uint64_t;

// Hard limits of a parse. A request line longer than max_line_bytes is refused before parsing.
struct ParseLimits {
  std::size_t max_line_bytes = 64 * 1024;
  std::size_t max_depth = 16;     // nesting of objects and arrays; the top-level object is depth 1
  std::size_t max_glosses = 256;  // items of one "glosses" array
  std::size_t max_gloss_bytes = 128;
};

// A point or a named locus of signing space that a sign is relocated to (two-bone IK target).
// Either `name` is set ("left", "right", ... as the planner knows them) or `position` (metres, in the
// avatar's frame: x right, y up, z forward).
struct Location {
  std::string name;
  std::optional<std::array<double, 3>> position;
  friend bool operator==(const Location&, const Location&) = default;
};

// One item of "glosses": the gloss and its modifiers (defaults: forward, speed 1, played once).
struct SayItem {
  std::string gloss;
  bool reverse = false;
  double speed = 1.0;        // in [kMinSpeed, kMaxSpeed]
  std::uint32_t repeat = 1;  // times played, in [1, kMaxRepeat]
  std::optional<Location> location;
  friend bool operator==(const SayItem&, const SayItem&) = default;
};

inline constexpr double kMinSpeed = 0.1;
inline constexpr double kMaxSpeed = 10.0;
inline constexpr std::uint32_t kMaxRepeat = 16;

// queue: play after what is playing and pending; interrupt: blend out what plays, drop what is pending.
enum class Priority : std::uint8_t { queue, interrupt };

// What `say` and `replace` hand to the dispatcher.
struct SayRequest {
  std::vector<SayItem> glosses;  // never empty
  Priority priority = Priority::queue;
  bool fingerspell = false;      // fingerspell glosses the corpus lacks instead of refusing them
  std::int64_t received_ns = 0;  // CLOCK_MONOTONIC time the server read the request's line
  std::optional<std::int64_t> request_id;
  std::uint32_t client = 0;  // the server's id of the client that sent it (for logs)
};

// Properties of `get` / `set`, with the type each takes: speed (number in [kMinSpeed, kMaxSpeed]),
// camera (string: a camera preset the player knows), idle (bool: idle motion on/off), gaze (bool).
enum class Property : std::uint8_t { speed, camera, idle, gaze };
// speed: double; camera: string; idle: bool; gaze: true (generated gaze), false (off) or the string
// kGazeViewer (looking at the viewer).
using PropertyValue = std::variant<bool, double, std::string>;
inline constexpr std::string_view kGazeViewer = "viewer";

std::string_view to_string(Property property);
std::optional<Property> property_from_string(std::string_view name);

// Event kinds, in the order of their bit in a subscription mask.
enum class EventKind : std::uint8_t {
  accepted,        // a say/replace was planned (the server publishes it from the PlanSummary)
  sign_start,      // the first frame showing a sign was shown
  sign_end,        // the last frame of a sign was shown
  utterance_done,  // an utterance finished, was cancelled or replaced
  underrun,        // the frame loop lacked decoded motion and held the last pose
  error,           // an asynchronous failure (the player's), or a refused connection
  overflow,        // this client's outbound queue was full: it is dropped after this event
};
inline constexpr std::size_t kEventKindCount = 7;
using EventMask = std::uint32_t;
inline constexpr EventMask kAllEvents = (EventMask{1} << kEventKindCount) - 1;
constexpr EventMask event_bit(EventKind kind) {
  return EventMask{1} << static_cast<unsigned>(kind);
}

std::string_view to_string(EventKind kind);  // the wire name: "sign-start"
std::optional<EventKind> event_kind_from_string(std::string_view name);

// How an utterance ended (utterance-done's "reason").
enum class DoneReason : std::uint8_t { finished, cancelled, replaced };
std::string_view to_string(DoneReason reason);

// Requests, one struct per command.
struct SayCommand {
  SayRequest say;
};
struct ReplaceCommand {
  UtteranceId utterance = 0;
  SayRequest say;
};
struct CancelCommand {
  std::optional<UtteranceId> utterance;
};  // none: cancel everything
struct ListGlossesCommand {};
struct GetCommand {
  Property property = Property::speed;
};
struct SetCommand {
  Property property = Property::speed;
  PropertyValue value;
};
struct SubscribeCommand {
  EventMask events = kAllEvents;
};
struct UnsubscribeCommand {
  EventMask events = kAllEvents;
};
struct PingCommand {};
// Counters of the server and the player's frame times (docs/protocol.md "stats"); `reset` starts a
// new frame-time window after this reply.
struct StatsCommand {
  bool reset = false;
};

using Command = std::variant<SayCommand, ReplaceCommand, CancelCommand, ListGlossesCommand, GetCommand,
                             SetCommand, SubscribeCommand, UnsubscribeCommand, PingCommand, StatsCommand>;

struct Request {
  std::optional<std::int64_t> request_id;  // absent: the reply's request_id is null
  Command command;
};

// A parse failure keeps the request_id when the line was a JSON object with an integer request_id,
// so that the error reply can still be matched by the client.
struct ParseFailure {
  Error error;
  std::optional<std::int64_t> request_id;
};

// Parses one line (without its '\n'; a trailing '\r' is allowed). `received_ns` is copied into say and
// replace requests.
std::expected<Request, ParseFailure> parse_request(std::string_view line, const ParseLimits& limits = {},
                                                   std::int64_t received_ns = 0);

// What the dispatcher chose for one sign of an utterance.
struct PlannedSign {
  std::string gloss;           // the gloss, or the letter's gloss for a fingerspelled word
  bool fingerspelled = false;  // part of a word spelt because the corpus lacks it
  std::uint32_t sequence = 0;  // the chosen MotionID: take, frames [frame_in, frame_out)
  std::uint32_t frame_in = 0;
  std::uint32_t frame_out = 0;
  std::int64_t start_offset_ns = 0;  // from the start of the utterance
  std::int64_t duration_ns = 0;
};

// The dispatcher's answer to say / replace.
struct PlanSummary {
  UtteranceId utterance = 0;
  std::vector<PlannedSign> signs;
  std::vector<std::string> fingerspelled_words;
  std::int64_t expected_duration_ns = 0;
  std::int64_t expected_start_ns = 0;  // CLOCK_MONOTONIC time the first sign is expected on screen
  std::int64_t planned_ns = 0;         // CLOCK_MONOTONIC time planning finished
};

struct GlossCount {
  std::string gloss;
  std::uint32_t count = 0;  // recorded instances in the corpus
};

// An event the player publishes. Views are only read during Server::publish(). Fields that do not
// apply to a kind are left at their defaults and are not written.
struct Event {
  EventKind kind = EventKind::error;
  UtteranceId utterance = 0;                 // 0: not about an utterance
  std::int32_t sign_index = -1;              // index in the utterance's plan (sign-start, sign-end)
  std::string_view gloss;                    // sign-start, sign-end
  DoneReason reason = DoneReason::finished;  // utterance-done
  std::int64_t received_ns = 0;              // when the utterance's request was read
  std::int64_t planned_ns = 0;               // when it was planned
  std::int64_t shown_ns = 0;                 // swap / page-flip time of the frame that showed it
  std::uint32_t count = 0;                   // underrun: frames held since the last underrun event
  std::string_view message;                  // error, overflow, underrun detail
};

// Appends one reply line: {"request_id": ID|null, "error": "success", "data": DATA}. `data_json` must
// be one valid JSON value ("null" when empty).
void append_success_reply(std::string& out, std::optional<std::int64_t> request_id,
                          std::string_view data_json);
// Appends {"request_id": ID|null, "error": MESSAGE, "code": ERRORCODE, "where": WHERE, "data": null}.
void append_error_reply(std::string& out, std::optional<std::int64_t> request_id, const Error& error);
// Appends one event line. Allocates nothing when `out` has the capacity.
void append_event(std::string& out, const Event& event);
// Appends the accepted event of a plan (kind accepted, with the plan).
void append_accepted_event(std::string& out, const PlanSummary& plan, std::int64_t received_ns,
                           std::optional<std::int64_t> request_id);

// JSON text of reply data.
std::string plan_json(const PlanSummary& plan);
std::string gloss_counts_json(const std::vector<GlossCount>& glosses);
std::string property_json(Property property, const PropertyValue& value);

// Appends `s` as a JSON string literal: escapes quotes, backslashes and control characters, and
// replaces each invalid UTF-8 byte with U+FFFD.
void append_json_string(std::string& out, std::string_view s);

}  // namespace signcom::ipc
