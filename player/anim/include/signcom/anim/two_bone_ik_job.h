#pragma once
// Analytic two-bone IK (shoulder - elbow - wrist) as a job: turns the shoulder and the elbow so that
// the wrist reaches a model-space target, the elbow bending toward a pole direction. Targets out of
// reach get the best effort: the arm straight toward the target (or folded as far as the bone lengths
// allow, for targets too close). The hand keeps its local rotation (it follows the forearm).

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace signcom::anim {

struct TwoBoneIkJob {
  // Model-space positions of the three joints, from the pose being corrected.
  glm::vec3 shoulder{0.0f}, elbow{0.0f}, wrist{0.0f};
  // Model-space rotations of the shoulder's parent, the shoulder and the elbow joints.
  glm::quat parent_model{1, 0, 0, 0}, shoulder_model{1, 0, 0, 0}, elbow_model{1, 0, 0, 0};
  // Where the wrist should go and the direction the elbow should point to (model space).
  glm::vec3 target{0.0f};
  glm::vec3 pole{0.0f, -1.0f, 0.0f};
  // 0 keeps the pose, 1 applies the solution fully (slerp in between).
  float weight = 1.0f;

  // In: the local rotations of the shoulder and elbow joints. Out: corrected. Not owned.
  glm::quat* shoulder_local = nullptr;
  glm::quat* elbow_local = nullptr;
  // Out, optional: whether the target lies within reach (the wrist reaches it exactly).
  bool* reached = nullptr;

  // True when the outputs are set, the bones have non-zero length and the weight is in [0, 1].
  bool Validate() const;
  bool Run() const;
};

}  // namespace signcom::anim
