#include "signcom/anim/local_to_model_job.h"

#include <glm/gtc/quaternion.hpp>

namespace signcom::anim {

bool LocalToModelJob::Validate() const {
  const std::size_t n = parents.size();
  if (n == 0 || local_rotations.size() != n || local_translations.size() != n ||
      model_rotations.size() != n || model_positions.size() != n)
    return false;
  if (!model_matrices.empty() && model_matrices.size() != n) return false;
  if (parents[0] >= 0) return false;
  for (std::size_t i = 1; i < n; ++i)
    if (parents[i] < 0 || static_cast<std::size_t>(parents[i]) >= i) return false;
  return true;
}

bool LocalToModelJob::Run() const {
  if (!Validate()) return false;
  model_rotations[0] = local_rotations[0];
  model_positions[0] = local_translations[0];
  for (std::size_t i = 1; i < parents.size(); ++i) {
    const auto p = static_cast<std::size_t>(parents[i]);
    model_rotations[i] = model_rotations[p] * local_rotations[i];
    model_positions[i] = model_positions[p] + model_rotations[p] * local_translations[i];
  }
  if (!model_matrices.empty()) {
    for (std::size_t i = 0; i < parents.size(); ++i) {
      glm::mat4 m = glm::mat4_cast(model_rotations[i]);
      m[3] = glm::vec4(model_positions[i], 1.0f);
      model_matrices[i] = m;
    }
  }
  return true;
}

}  // namespace signcom::anim
