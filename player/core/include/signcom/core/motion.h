#pragma once
// Sampled skeletal motion and face-marker tracks: what the importers produce and what the pack
// stores, frame by frame.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/skeleton.h"

namespace signcom {

// Local joint transforms at a fixed rate. Frame f, joint j is at index f * joint_count + j.
// translations hold the bind offset for joints without position channels, so that every joint
// has a full local transform. animated_translation[j] says whether joint j has position channels
// in its source (the root, usually).
struct Motion {
  Skeleton skeleton;
  double frame_time = 0.01;  // seconds per frame
  std::uint32_t frame_count = 0;
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<std::uint8_t> animated_translation;  // per joint, 0 or 1

  std::size_t joint_count() const { return skeleton.joint_count(); }
  std::span<const glm::quat> frame_rotations(std::uint32_t f) const {
    return {rotations.data() + std::size_t{f} * joint_count(), joint_count()};
  }
  std::span<const glm::vec3> frame_translations(std::uint32_t f) const {
    return {translations.data() + std::size_t{f} * joint_count(), joint_count()};
  }
};

// 3D marker trajectories (face markers from C3D). Frame f, marker m is at index f * labels.size() + m.
// valid is 0 where the source marked the sample invalid (C3D residual < 0) or the marker is missing;
// the position there is unspecified (importers write 0).
struct MarkerSet {
  std::vector<std::string> labels;
  double rate = 100.0;  // frames per second
  std::uint32_t frame_count = 0;
  std::vector<glm::vec3> positions;
  std::vector<std::uint8_t> valid;

  std::size_t marker_count() const { return labels.size(); }
};

}  // namespace signcom
