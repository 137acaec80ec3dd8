#include "signcom/anim/playback.h"

#include <algorithm>
#include <cmath>

namespace signcom::anim {

PlayRange play_range(const PlaybackParams& p) {
  const double rate = p.motion.rate;
  PlayRange r;
  r.first = static_cast<double>(p.motion.frame_in) + p.trim_in * rate;
  r.last = static_cast<double>(p.motion.frame_out) - 1.0 - p.trim_out * rate;
  return r;
}

bool playback_valid(const PlaybackParams& p) {
  if (!(p.motion.rate > 0.0) || !std::isfinite(p.motion.rate)) return false;
  if (!(p.speed > 0.0) || !std::isfinite(p.speed)) return false;
  if (!(p.trim_in >= 0.0) || !(p.trim_out >= 0.0) || !std::isfinite(p.trim_in + p.trim_out)) return false;
  if (p.motion.frame_out <= p.motion.frame_in || p.repeat_count == 0) return false;
  const PlayRange r = play_range(p);
  return r.last >= r.first;
}

double play_length(const PlaybackParams& p) {
  const PlayRange r = play_range(p);
  const double span = std::max(0.0, r.last - r.first);
  const double fps = p.motion.rate * p.speed;
  if (p.style == PlayStyle::repeat) return static_cast<double>(p.repeat_count) * (span + 1.0) / fps;
  return span / fps;
}

double playback_frame(const PlaybackParams& p, double local_time) {
  const PlayRange r = play_range(p);
  const double span = std::max(0.0, r.last - r.first);
  const double lf = std::max(0.0, local_time) * p.motion.rate * p.speed;
  switch (p.style) {
    case PlayStyle::once:
      return r.first + std::min(lf, span);
    case PlayStyle::reverse:
      return r.last - std::min(lf, span);
    case PlayStyle::repeat:
      return std::min(r.first + std::fmod(lf, span + 1.0), r.first + span);
  }
  return r.first;
}

}  // namespace signcom::anim
