#pragma once
// Interpolation between two recorded frames of a set of joints, as a job: spans in and out, owns
// nothing, allocates nothing. A motion source's sample path runs it once per body part.
//
// Entry k of the frame arrays belongs to joint joints[k] (translated_joints[k]) of the output pose:
//   rotations[joints[k]] = slerp(rotations0[k], rotations1[k], t), on the shorter arc, unit length
//   translations[translated_joints[k]] = translations0[k] + (translations1[k] - translations0[k]) * t
// t = 0 copies frame 0 as it is. Joints not listed are left untouched. Rotations are interpolated four
// at a time; the slerp takes arc cosine and sine from polynomials and agrees with the scalar formula
// (acos and sin of the C library, then normalised) within 1e-6 per component on unit quaternions.

#include <cstdint>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace signcom::anim {

struct FrameInterpolationJob {
  // The two frames' rotations of the listed joints, in the order of `joints` (rotations1 may be
  // the same span as rotations0), and the pose joint each entry is written to.
  std::span<const glm::quat> rotations0, rotations1;
  std::span<const std::uint16_t> joints;
  // Likewise for the joints with animated translation.
  std::span<const glm::vec3> translations0, translations1;
  std::span<const std::uint16_t> translated_joints;
  // The weight of frame 1, in [0, 1].
  float t = 0.0f;
  // The output pose: every index in joints and translated_joints must lie inside it.
  std::span<glm::quat> rotations;
  std::span<glm::vec3> translations;

  // True when the frame arrays match their joint lists in size and t lies in [0, 1].
  bool Validate() const;
  // Writes the listed joints; false (and nothing written) when Validate() fails.
  bool Run() const;
};

}  // namespace signcom::anim
