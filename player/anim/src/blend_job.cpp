#include "signcom/anim/blend_job.h"

#include <algorithm>

#include "quat_math.h"

namespace signcom::anim {

bool BlendLayerJob::Validate() const {
  const std::size_t n = rotations.size();
  return n != 0 && layer_rotations.size() == n && layer_translations.size() == n &&
         layer_weights.size() == n && translations.size() == n && accumulated.size() == n &&
         remaining.size() == n;
}

bool BlendLayerJob::Run() const {
  if (!Validate()) return false;
  for (std::size_t j = 0; j < rotations.size(); ++j) {
    const float take = std::clamp(layer_weights[j], 0.0f, 1.0f) * remaining[j];
    if (!(take > 0.0f)) continue;
    const float total = accumulated[j] + take;
    if (accumulated[j] <= 0.0f) {
      rotations[j] = layer_rotations[j];
      translations[j] = layer_translations[j];
    } else {
      const float f = take / total;
      rotations[j] = detail::slerp(rotations[j], layer_rotations[j], f);
      translations[j] += (layer_translations[j] - translations[j]) * f;
    }
    accumulated[j] = total;
    remaining[j] = std::max(0.0f, remaining[j] - take);
  }
  return true;
}

void reset_accumulation(std::span<float> accumulated, std::span<float> remaining) {
  std::fill(accumulated.begin(), accumulated.end(), 0.0f);
  std::fill(remaining.begin(), remaining.end(), 1.0f);
}

}  // namespace signcom::anim
