#pragma once
// Playback of recorded motion: which source frame a playback controller shows at a local time, for
// the paper's styles once / repeat / reverse, with speed and trim.

#include <cstdint>

#include "signcom/core/body_part.h"

namespace signcom::anim {

enum class PlayStyle : std::uint8_t {
  once,     // first to last frame, then the last frame held
  repeat,   // first to last, again from the first (period: last - first + 1 frames)
  reverse,  // last to first frame, frame for frame, then the first frame held
};

// A recorded range: frames [frame_in, frame_out) of `sequence`, recorded at `rate` frames per second
// (an index::MotionId's range, with its sequence's rate), driving `parts` (0 when unknown).
struct MotionRef {
  std::uint32_t sequence = 0;
  std::uint32_t frame_in = 0;
  std::uint32_t frame_out = 0;
  double rate = 100.0;
  PartMask parts = 0;
};

struct PlaybackParams {
  MotionRef motion;
  PlayStyle style = PlayStyle::once;
  double speed = 1.0;              // > 0: source seconds per second
  double trim_in = 0.0;            // source seconds removed at the start (>= 0)
  double trim_out = 0.0;           // source seconds removed at the end (>= 0)
  std::uint32_t repeat_count = 1;  // repeat style: plays in the natural duration (>= 1)
};

// First and last (fractional) source frames left after trimming; last >= first when valid.
struct PlayRange {
  double first = 0.0;
  double last = 0.0;
};
PlayRange play_range(const PlaybackParams& p);

// True when the range is non-empty after trimming, speed and rate are finite and positive.
bool playback_valid(const PlaybackParams& p);

// Seconds the controller takes to show its frames: (last - first) / (rate x speed) for once and
// reverse (the last frame is reached at that time), repeat_count periods for repeat.
double play_length(const PlaybackParams& p);

// Source frame shown `local_time` seconds after the controller's start (clamped to the range).
double playback_frame(const PlaybackParams& p, double local_time);

}  // namespace signcom::anim
