#pragma once
// Interpolation between two recorded frames, as Streamer::sample uses it: the fractional frame is
// clamped to the sequence and split into the two nearest frames and a weight; rotations follow the
// shortest arc (slerp, normalised), positions a straight line.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace signcom::stream {

// Frames f0 <= f1 = min(f0 + 1, count - 1) around a fractional frame, and the weight t of f1 in [0, 1).
struct FramePair {
  std::uint32_t f0 = 0, f1 = 0;
  float t = 0.0f;
};

// `frame` clamped to [0, count - 1] (NaN gives 0); count must be > 0.
inline FramePair frame_pair(double frame, std::uint32_t count) {
  const double last = static_cast<double>(count - 1);
  const double x = std::isnan(frame) ? 0.0 : std::clamp(frame, 0.0, last);
  FramePair p;
  p.f0 = static_cast<std::uint32_t>(x);
  p.f1 = std::min(p.f0 + 1, count - 1);
  p.t = p.f1 == p.f0 ? 0.0f : static_cast<float>(x - static_cast<double>(p.f0));
  return p;
}

// Shortest-arc spherical interpolation, normalised; t = 0 gives a exactly.
inline glm::quat slerp_shortest(const glm::quat& a, glm::quat b, float t) {
  if (t == 0.0f) return a;
  float d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (d < 0.0f) {
    b = -b;
    d = -d;
  }
  float wa = 1.0f - t, wb = t;
  if (d < 0.9995f) {  // otherwise the arc is short enough for a normalised lerp
    const float theta = std::acos(d);
    const float s = std::sin(theta);
    wa = std::sin(wa * theta) / s;
    wb = std::sin(wb * theta) / s;
  }
  const glm::quat r(wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z);
  const float n = std::sqrt(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
  return n > 0.0f ? glm::quat(r.w / n, r.x / n, r.y / n, r.z / n) : a;
}

inline glm::vec3 lerp(const glm::vec3& a, const glm::vec3& b, float t) {
  return t == 0.0f ? a : a + (b - a) * t;
}

}  // namespace signcom::stream
