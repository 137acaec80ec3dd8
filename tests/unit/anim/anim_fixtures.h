#pragma once
// Small skeletons and motions with hand-computable poses for the anim tests.

#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "signcom/core/motion.h"
#include "signcom/core/skeleton.h"

namespace signcom::anim::test {

inline glm::quat rot_z(float degrees) {
  return glm::angleAxis(glm::radians(degrees), glm::vec3(0, 0, 1));
}
inline glm::quat rot_x(float degrees) {
  return glm::angleAxis(glm::radians(degrees), glm::vec3(1, 0, 0));
}

// Angle in degrees between two rotations.
inline float angle_between(const glm::quat& a, const glm::quat& b) {
  const float d = std::min(1.0f, std::abs(glm::dot(glm::normalize(a), glm::normalize(b))));
  return glm::degrees(2.0f * std::acos(d));
}

// Hips (LowerBody) > Spine (Spine) > RightArm (RightUpper) > RightHandIndex1 (RightFingers), offsets
// of 10 along +Y then -X.
inline Skeleton tiny_skeleton() {
  Skeleton s;
  s.names = {"Hips", "Spine", "RightArm", "RightHandIndex1"};
  s.parents = {-1, 0, 1, 2};
  s.offsets = {{0, 100, 0}, {0, 10, 0}, {-10, 0, 0}, {-10, 0, 0}};
  s.parts = {BodyPart::LowerBody, BodyPart::Spine, BodyPart::RightUpper, BodyPart::RightFingers};
  return s;
}

// `frames` frames at 100 Hz; frame f rotates every joint by (base + f) degrees about Z; the root
// translates by (f, 0, 0) from its offset.
inline Motion ramp_motion(const Skeleton& s, std::uint32_t frames, float base) {
  Motion m;
  m.skeleton = s;
  m.frame_time = 0.01;
  m.frame_count = frames;
  const std::size_t n = s.joint_count();
  m.animated_translation.assign(n, 0);
  m.animated_translation[0] = 1;
  for (std::uint32_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < n; ++j) {
      m.rotations.push_back(rot_z(base + static_cast<float>(f)));
      m.translations.push_back(j == 0 ? s.offsets[0] + glm::vec3(static_cast<float>(f), 0, 0) : s.offsets[j]);
    }
  return m;
}

}  // namespace signcom::anim::test
