#pragma once
// Synthetic motion for the pack tests, the golden-pack generator and bench_pack: deterministic
// formulas, so that a test can recompute what a pack must hold without the writer.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "signcom/core/motion.h"
#include "signcom/core/skeleton.h"

namespace signcom::test {

// Joint j's local rotation at frame f: smooth turns about a per-joint axis.
inline glm::quat synthetic_rotation(std::size_t j, std::uint32_t f) {
  const float t = static_cast<float>(f) * 0.01f;
  const float a = static_cast<float>(j) * 0.61f;
  const glm::vec3 axis = glm::normalize(glm::vec3(std::sin(a) + 0.2f, 1.0f, std::cos(a)));
  const float angle = 0.9f * std::sin(1.7f * t + a) + 0.3f * std::cos(0.5f * t);
  return glm::angleAxis(angle, axis);
}

// Root position at frame f (centimetres).
inline glm::vec3 synthetic_root(std::uint32_t f) {
  const float t = static_cast<float>(f) * 0.01f;
  return {10.0f * std::sin(t), 95.0f + 2.0f * std::cos(3.0f * t), 5.0f * t};
}

// Face marker m at frame f (centimetres, head space); marker 1 is invalid on every 4th frame.
inline glm::vec3 synthetic_marker(std::size_t m, std::uint32_t f) {
  const float t = static_cast<float>(f) * 0.01f;
  const float a = static_cast<float>(m);
  return {3.0f * std::cos(a) + 0.2f * std::sin(4.0f * t + a), 2.0f * std::sin(a) + 0.1f * std::cos(5.0f * t),
          8.0f + 0.05f * a};
}
inline bool synthetic_marker_valid(std::size_t m, std::uint32_t f) {
  return !(m == 1 && f % 4 == 0);
}

// A motion over `skeleton`: joint 0 has animated translation, the others keep their bind offsets.
inline Motion synthetic_motion(const Skeleton& skeleton, std::uint32_t frames, double frame_time = 0.01) {
  Motion m;
  m.skeleton = skeleton;
  m.frame_time = frame_time;
  m.frame_count = frames;
  const std::size_t n = skeleton.joint_count();
  m.animated_translation.assign(n, 0);
  m.animated_translation[0] = 1;
  for (std::uint32_t f = 0; f < frames; ++f) {
    for (std::size_t j = 0; j < n; ++j) {
      m.rotations.push_back(synthetic_rotation(j, f));
      m.translations.push_back(j == 0 ? synthetic_root(f) : skeleton.offsets[j]);
    }
  }
  return m;
}

inline MarkerSet synthetic_markers(std::size_t count, std::uint32_t frames, double rate = 100.0) {
  MarkerSet s;
  s.rate = rate;
  s.frame_count = frames;
  for (std::size_t m = 0; m < count; ++m) {
    std::string label = "M";  // appended, not "M" + ...: g++ 12 warns falsely (-Wrestrict) on that
    label += std::to_string(m);
    s.labels.push_back(std::move(label));
  }
  for (std::uint32_t f = 0; f < frames; ++f) {
    for (std::size_t m = 0; m < count; ++m) {
      const bool ok = synthetic_marker_valid(m, f);
      s.positions.push_back(ok ? synthetic_marker(m, f) : glm::vec3(0.0f));
      s.valid.push_back(ok ? 1 : 0);
    }
  }
  return s;
}

// Five joints over three parts: Hips (LowerBody), RightArm and RightHand (RightUpper),
// RightIndex1 (RightFingers), with one end site.
inline Skeleton small_skeleton() {
  Skeleton k;
  k.names = {"Hips", "RightArm", "RightHand", "RightIndex1", "LeftArm"};
  k.parents = {kNoParent, 0, 1, 2, 0};
  k.offsets = {glm::vec3(0, 95, 0), glm::vec3(-15, 45, 0), glm::vec3(-28, 0, 0), glm::vec3(-4, 0, 1),
               glm::vec3(15, 45, 0)};
  k.parts = {BodyPart::LowerBody, BodyPart::RightUpper, BodyPart::RightUpper, BodyPart::RightFingers,
             BodyPart::LeftUpper};
  k.end_sites = {{3, glm::vec3(-3, 0, 0)}};
  return k;
}

// About `joints` joints spread over the seven leaf parts like a signer's skeleton (few in the legs
// and spine, many in the fingers), as a chain per part hung from the root.
inline Skeleton wide_skeleton(std::size_t joints = 70) {
  Skeleton k;
  const BodyPart order[] = {BodyPart::LowerBody,  BodyPart::Spine,        BodyPart::Head,
                            BodyPart::RightUpper, BodyPart::RightFingers, BodyPart::LeftUpper,
                            BodyPart::LeftFingers};
  const double share[] = {0.12, 0.06, 0.06, 0.06, 0.32, 0.06, 0.32};
  for (std::size_t p = 0; p < 7; ++p) {
    const auto count =
        std::max<std::size_t>(1, static_cast<std::size_t>(share[p] * static_cast<double>(joints)));
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t j = k.names.size();
      std::string name(to_string(order[p]));
      name += std::to_string(i);
      k.names.push_back(std::move(name));
      k.parents.push_back(j == 0 ? kNoParent : static_cast<std::int16_t>(i == 0 ? 0 : j - 1));
      k.offsets.push_back(glm::vec3(1.0f, 2.0f, 0.5f));
      k.parts.push_back(order[p]);
    }
  }
  return k;
}

}  // namespace signcom::test
