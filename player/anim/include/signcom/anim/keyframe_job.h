#pragma once
// Keyframe interpolation as a job: a few key poses of some joints, interpolated at a time with slerp
// (piecewise) or squad (Shoemake's spherical cubic, C1 through the keys).

#include <cstdint>
#include <span>

#include <glm/gtc/quaternion.hpp>

namespace signcom::anim {

enum class KeyInterp : std::uint8_t { slerp, squad };

struct KeyframeJob {
  // Key times in seconds, strictly increasing, at least one.
  std::span<const double> times;
  // Key k's rotation of joints[i] is key_rotations[k * joints.size() + i].
  std::span<const glm::quat> key_rotations;
  std::span<const std::uint16_t> joints;
  KeyInterp interp = KeyInterp::slerp;
  // Time to sample (clamped to the first and last keys).
  double time = 0.0;
  // Local rotations of the whole skeleton: the joints listed are written, the others untouched.
  std::span<glm::quat> rotations;

  // True when the sizes agree, times increase and every joint index is inside `rotations`.
  bool Validate() const;
  bool Run() const;
};

}  // namespace signcom::anim
