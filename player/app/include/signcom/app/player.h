#pragma once
// signcom-player as a function (main.cpp calls it; tests call it in-process): opens the pack,
// plans --say or parses --script, streams, runs the frame loop on the chosen display and writes
// the statistics and the plan.

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "signcom/anim/timeline.h"
#include "signcom/app/frame_loop.h"
#include "signcom/app/options.h"
#include "signcom/plan/planner.h"
#include "signcom/stream/streamer.h"

namespace signcom::app {

// Everything a run needs, assembled from options (pack, planner, timeline, streamer).
struct Session {
  std::unique_ptr<pack::PackReader> pack;
  std::unique_ptr<plan::Planner> planner;
  std::optional<plan::Plan> plan;  // set for --say
  std::unique_ptr<anim::Timeline> timeline;
  std::unique_ptr<stream::Streamer> streamer;
  double duration = 0.0;  // seconds to run
  // Counted from the streamer's event callback (frame thread for underruns: no allocation).
  std::shared_ptr<std::atomic<std::uint64_t>> damaged_events =
      std::make_shared<std::atomic<std::uint64_t>>(0);
};

// Builds the session. Errors: display not built, pack unreadable, say/script errors (unknown gloss,
// syntax), streamer creation.
Result<Session> open_session(const PlayerOptions& options, std::ostream& log);

// The stats JSON: frames, underruns, stream_underruns, damaged, late_frames, anim_us_p50/p99/max,
// resident_bytes_max (VmHWM), fps, duration_s, realtime.
std::string stats_to_json(const LoopStats& stats, const PlayerOptions& options, double duration);

// VmHWM of this process in bytes (0 when /proc/self/status cannot be read).
std::uint64_t resident_bytes_max();

// The whole program: returns the exit status (0, or 1 after printing the error to `err`).
int run_player(const PlayerOptions& options, std::ostream& out, std::ostream& err);

}  // namespace signcom::app
