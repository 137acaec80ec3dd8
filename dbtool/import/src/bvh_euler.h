#pragma once
// Euler angle <-> quaternion conversions shared by the BVH reader and writer (private).
// Angles are in degrees; rotations compose intrinsically in the order the channels are listed,
// so the axes {Z, X, Y} give q = Rz * Rx * Ry.

#include <array>
#include <cmath>
#include <numbers>

#include <glm/gtc/quaternion.hpp>

namespace signcom::import::detail {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Unit quaternion of a rotation by `degrees` about the coordinate axis `axis` (0 = X, 1 = Y, 2 = Z).
inline glm::dquat axis_rotation(int axis, double degrees) {
  const double h = 0.5 * degrees * kDegToRad;
  const double s = std::sin(h);
  glm::dquat q(std::cos(h), 0.0, 0.0, 0.0);
  q[axis] = s;  // glm stores x, y, z, w: component `axis` is the matching imaginary part.
  return q;
}

// Euler angles (degrees) for q = Rz(a) * Rx(b) * Ry(c), returned as {a, b, c}. At gimbal lock
// (b = +-90 degrees) c is 0 and a carries the whole remaining rotation.
inline std::array<double, 3> quat_to_euler_zxy(const glm::quat& qf) {
  glm::dquat q(qf);
  const double len = glm::length(q);
  if (!(len > 0.0)) return {0.0, 0.0, 0.0};
  q /= len;
  const glm::dmat3 m = glm::mat3_cast(q);  // column-major: m[col][row]
  // For M = Rz(a) Rx(b) Ry(c): M21 = sin b, M01 = -sin a cos b, M11 = cos a cos b,
  // M20 = -cos b sin c, M22 = cos b cos c (row, column).
  const double m01 = m[1][0], m11 = m[1][1], m21 = m[1][2];
  const double m20 = m[0][2], m22 = m[2][2];
  const double m00 = m[0][0], m10 = m[0][1];
  const double cb = std::sqrt(m01 * m01 + m11 * m11);
  const double b = std::atan2(m21, cb);
  double a = 0.0, c = 0.0;
  if (cb > 1e-12) {
    a = std::atan2(-m01, m11);
    c = std::atan2(-m20, m22);
  } else {
    a = std::atan2(m10, m00);
  }
  return {a * kRadToDeg, b * kRadToDeg, c * kRadToDeg};
}

}  // namespace signcom::import::detail
