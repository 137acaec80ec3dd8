#include "signcom/anim/keyframe_job.h"

#include <algorithm>

#include "quat_math.h"

namespace signcom::anim {
namespace {

// Shoemake's inner control point at key q with neighbours prev and next.
glm::quat squad_control(const glm::quat& prev, const glm::quat& q, const glm::quat& next) {
  const glm::quat inv = glm::inverse(q);
  glm::quat a = inv * next, b = inv * prev;
  if (a.w < 0.0f) a = -a;
  if (b.w < 0.0f) b = -b;
  return glm::normalize(q * detail::exp_pure(-0.25f * (detail::log_unit(a) + detail::log_unit(b))));
}

// Key k of joint i, with mirrored keys past both ends (so that evenly turning keys stay even).
glm::quat key_at(std::span<const glm::quat> keys, std::size_t n, std::size_t key_count, std::ptrdiff_t k,
                 std::size_t i) {
  if (k < 0) {
    const glm::quat q0 = keys[i], q1 = keys[n + i];
    return glm::normalize(q0 * glm::inverse(q1) * q0);
  }
  if (static_cast<std::size_t>(k) >= key_count) {
    const glm::quat ql = keys[(key_count - 1) * n + i], qp = keys[(key_count - 2) * n + i];
    return glm::normalize(ql * glm::inverse(qp) * ql);
  }
  return keys[static_cast<std::size_t>(k) * n + i];
}

}  // namespace

bool KeyframeJob::Validate() const {
  if (times.empty() || key_rotations.size() != times.size() * joints.size()) return false;
  for (std::size_t k = 1; k < times.size(); ++k)
    if (!(times[k] > times[k - 1])) return false;
  for (std::uint16_t j : joints)
    if (j >= rotations.size()) return false;
  return true;
}

bool KeyframeJob::Run() const {
  if (!Validate()) return false;
  const std::size_t n = joints.size(), kc = times.size();
  if (kc == 1 || time <= times.front()) {
    for (std::size_t i = 0; i < n; ++i) rotations[joints[i]] = key_rotations[i];
    return true;
  }
  if (time >= times.back()) {
    for (std::size_t i = 0; i < n; ++i) rotations[joints[i]] = key_rotations[(kc - 1) * n + i];
    return true;
  }
  const auto it = std::upper_bound(times.begin(), times.end(), time);
  const auto k = static_cast<std::size_t>(it - times.begin()) - 1;
  const auto u = static_cast<float>((time - times[k]) / (times[k + 1] - times[k]));
  const auto ks = static_cast<std::ptrdiff_t>(k);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::quat q0 = key_rotations[k * n + i];
    glm::quat q1 = key_rotations[(k + 1) * n + i];
    if (interp == KeyInterp::slerp) {
      rotations[joints[i]] = detail::slerp(q0, q1, u);
      continue;
    }
    if (glm::dot(q0, q1) < 0.0f) q1 = -q1;
    const glm::quat s0 = squad_control(key_at(key_rotations, n, kc, ks - 1, i), q0, q1);
    const glm::quat s1 = squad_control(q0, q1, key_at(key_rotations, n, kc, ks + 2, i));
    rotations[joints[i]] =
        detail::slerp(detail::slerp(q0, q1, u), detail::slerp(s0, s1, u), 2.0f * u * (1.0f - u));
  }
  return true;
}

}  // namespace signcom::anim
