#pragma once
// Quaternion helpers shared by the jobs (private to signcom::anim).

#include <cmath>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace signcom::anim::detail {

// Spherical linear interpolation on the shorter arc; t in [0, 1]. Falls back to a normalised lerp
// when the two rotations are within about 0.5 degrees, where slerp and nlerp agree to float precision.
inline glm::quat slerp(const glm::quat& a, glm::quat b, float t) {
  float c = glm::dot(a, b);
  if (c < 0.0f) {
    b = -b;
    c = -c;
  }
  if (c > 0.99996f) return glm::normalize(a * (1.0f - t) + b * t);
  const float angle = std::acos(c);
  const float s = 1.0f / std::sin(angle);
  return a * (std::sin((1.0f - t) * angle) * s) + b * (std::sin(t * angle) * s);
}

// The shortest rotation taking unit vector `from` onto unit vector `to`.
inline glm::quat rotation_between(const glm::vec3& from, const glm::vec3& to) {
  const float c = glm::dot(from, to);
  if (c < -0.999999f) {
    glm::vec3 axis = glm::cross(glm::vec3(1.0f, 0.0f, 0.0f), from);
    if (glm::dot(axis, axis) < 1e-6f) axis = glm::cross(glm::vec3(0.0f, 1.0f, 0.0f), from);
    return glm::angleAxis(3.14159265358979f, glm::normalize(axis));
  }
  const glm::vec3 axis = glm::cross(from, to);
  return glm::normalize(glm::quat(1.0f + c, axis.x, axis.y, axis.z));
}

// Logarithm and exponential of unit quaternions (pure quaternions as vec3), for squad.
inline glm::vec3 log_unit(const glm::quat& q) {
  const glm::vec3 v(q.x, q.y, q.z);
  const float s = glm::length(v);
  if (s < 1e-7f) return glm::vec3(0.0f);
  return v * (std::atan2(s, q.w) / s);
}
inline glm::quat exp_pure(const glm::vec3& v) {
  const float a = glm::length(v);
  if (a < 1e-7f) return glm::quat(1.0f, v.x, v.y, v.z);
  const glm::vec3 u = v * (std::sin(a) / a);
  return glm::quat(std::cos(a), u.x, u.y, u.z);
}

// Rotation by Euler angles in degrees, X applied first, then Y, then Z (q = qz * qy * qx).
inline glm::quat from_euler_degrees(const glm::vec3& deg) {
  const glm::vec3 r = glm::radians(deg);
  return glm::angleAxis(r.z, glm::vec3(0, 0, 1)) * glm::angleAxis(r.y, glm::vec3(0, 1, 0)) *
         glm::angleAxis(r.x, glm::vec3(1, 0, 0));
}

}  // namespace signcom::anim::detail
