#pragma once
// Local-to-model forward kinematics as a job: parents first (parents[i] < i), no allocation.

#include <cstdint>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace signcom::anim {

struct LocalToModelJob {
  // Skeleton::parents: parents[0] == -1, 0 <= parents[i] < i otherwise.
  std::span<const std::int16_t> parents;
  // Local rotation and translation of each joint.
  std::span<const glm::quat> local_rotations;
  std::span<const glm::vec3> local_translations;
  // Model-space rotation and position of each joint (written).
  std::span<glm::quat> model_rotations;
  std::span<glm::vec3> model_positions;
  // Optional: model-space matrices (rotation and translation, unit scale); empty to skip.
  std::span<glm::mat4> model_matrices;

  // True when the spans agree in size (matrices empty or of the same size) and the parents are
  // ordered.
  bool Validate() const;
  bool Run() const;
};

}  // namespace signcom::anim
