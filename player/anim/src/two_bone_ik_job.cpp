#include "signcom/anim/two_bone_ik_job.h"

#include <algorithm>
#include <cmath>

#include "quat_math.h"

namespace signcom::anim {

bool TwoBoneIkJob::Validate() const {
  if (shoulder_local == nullptr || elbow_local == nullptr) return false;
  if (!(weight >= 0.0f && weight <= 1.0f)) return false;
  return glm::length(elbow - shoulder) > 1e-6f && glm::length(wrist - elbow) > 1e-6f;
}

bool TwoBoneIkJob::Run() const {
  if (!Validate()) return false;
  const float l1 = glm::length(elbow - shoulder);
  const float l2 = glm::length(wrist - elbow);
  const glm::vec3 to_target = target - shoulder;
  const float dist = glm::length(to_target);
  if (!(dist > 1e-6f) || !std::isfinite(dist)) {
    if (reached) *reached = false;
    return true;  // No direction to reach toward: the pose stays.
  }
  const glm::vec3 u = to_target / dist;
  const float dmin = std::abs(l1 - l2) + 1e-5f * (l1 + l2);
  const float dmax = l1 + l2;
  const float d = std::clamp(dist, dmin, dmax);
  if (reached) *reached = dist >= dmin && dist <= dmax;

  // The bending plane: the pole's part perpendicular to the reach axis, else the current elbow's.
  glm::vec3 v = pole - u * glm::dot(pole, u);
  if (glm::dot(v, v) < 1e-8f) v = (elbow - shoulder) - u * glm::dot(elbow - shoulder, u);
  if (glm::dot(v, v) < 1e-8f)
    v = glm::cross(u, std::abs(u.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0));
  v = glm::normalize(v);

  // Law of cosines at the shoulder gives the elbow; the wrist goes along the reach axis.
  const float cos_a = std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0f * l1 * d), -1.0f, 1.0f);
  const float sin_a = std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a));
  const glm::vec3 new_elbow = shoulder + l1 * (cos_a * u + sin_a * v);
  const glm::vec3 new_wrist = shoulder + d * u;

  const glm::quat q1 =
      detail::rotation_between(glm::normalize(elbow - shoulder), glm::normalize(new_elbow - shoulder));
  const glm::vec3 forearm = q1 * (wrist - elbow);
  const glm::quat q2 =
      detail::rotation_between(glm::normalize(forearm), glm::normalize(new_wrist - new_elbow));
  const glm::quat new_shoulder_model = glm::normalize(q1 * shoulder_model);
  const glm::quat new_elbow_model = glm::normalize(q2 * q1 * elbow_model);
  const glm::quat solved_shoulder = glm::normalize(glm::inverse(parent_model) * new_shoulder_model);
  const glm::quat solved_elbow = glm::normalize(glm::inverse(new_shoulder_model) * new_elbow_model);
  *shoulder_local = detail::slerp(*shoulder_local, solved_shoulder, weight);
  *elbow_local = detail::slerp(*elbow_local, solved_elbow, weight);
  return true;
}

}  // namespace signcom::anim
