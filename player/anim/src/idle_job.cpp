#include "signcom/anim/idle_job.h"

#include <cmath>

namespace signcom::anim {
namespace {

constexpr double kTwoPi = 6.283185307179586;

std::uint64_t mix(std::uint64_t x) {
  // splitmix64 finaliser.
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from (seed, key).
double hash01(std::uint64_t seed, std::int64_t key) {
  return static_cast<double>(mix(seed ^ mix(static_cast<std::uint64_t>(key))) >> 11) * 0x1.0p-53;
}

glm::quat axis_angle(float degrees, float x, float y, float z) {
  return glm::angleAxis(glm::radians(degrees), glm::vec3(x, y, z));
}

}  // namespace

float idle_noise(std::uint64_t seed, double x) {
  const double k = std::floor(x);
  const double f = x - k;
  const auto ki = static_cast<std::int64_t>(k);
  const double a = 2.0 * hash01(seed, ki) - 1.0, b = 2.0 * hash01(seed, ki + 1) - 1.0;
  const double s = f * f * (3.0 - 2.0 * f);
  return static_cast<float>(a + (b - a) * s);
}

float idle_blink(const IdleParams& p, double t) {
  if (!(p.blink_interval > 0.0f) || !(p.blink_duration > 0.0f) || !(t >= 0.0)) return 0.0f;
  const double interval = std::max<double>(p.blink_interval, p.blink_duration);
  const double cell = std::floor(t / interval);
  const double start = cell * interval + hash01(p.seed ^ 0xb1u, static_cast<std::int64_t>(cell)) *
                                             (interval - static_cast<double>(p.blink_duration));
  const double u = (t - start) / static_cast<double>(p.blink_duration);
  if (u < 0.0 || u > 1.0) return 0.0f;
  return static_cast<float>(std::sin(u * 3.141592653589793));
}

bool IdleJob::Validate() const {
  if (params == nullptr || rotations.size() != translations.size()) return false;
  for (std::uint16_t j : spine_joints)
    if (j >= rotations.size()) return false;
  const auto n = static_cast<int>(rotations.size());
  return hips < n && head < n && amount >= 0.0f && amount <= 1.0f;
}

bool IdleJob::Run() const {
  if (!Validate()) return false;
  if (amount == 0.0f) return true;
  const IdleParams& p = *params;
  if (!spine_joints.empty() && p.breath_period > 0.0f) {
    const double phase = kTwoPi * time / static_cast<double>(p.breath_period);
    const float per_joint = p.breath_degrees * amount * static_cast<float>(std::sin(phase)) /
                            static_cast<float>(spine_joints.size());
    for (std::uint16_t j : spine_joints) rotations[j] = rotations[j] * axis_angle(per_joint, 1, 0, 0);
  }
  const double x = p.sway_period > 0.0f ? time / static_cast<double>(p.sway_period) : 0.0;
  if (hips >= 0) {
    const float shift = idle_noise(p.seed, x);
    const float sway = p.sway_degrees * amount;
    translations[static_cast<std::size_t>(hips)].x += p.sway_cm * amount * shift;
    rotations[static_cast<std::size_t>(hips)] = rotations[static_cast<std::size_t>(hips)] *
                                                axis_angle(-sway * shift, 0, 0, 1) *
                                                axis_angle(sway * idle_noise(p.seed + 1, x), 0, 1, 0);
  }
  if (head >= 0) {
    const float drift = p.head_degrees * amount;
    rotations[static_cast<std::size_t>(head)] = rotations[static_cast<std::size_t>(head)] *
                                                axis_angle(drift * idle_noise(p.seed + 2, x * 1.7), 1, 0, 0) *
                                                axis_angle(drift * idle_noise(p.seed + 3, x * 1.3), 0, 1, 0);
  }
  return true;
}

}  // namespace signcom::anim
