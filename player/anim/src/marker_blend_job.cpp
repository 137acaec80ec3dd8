#include "signcom/anim/marker_blend_job.h"

#include <algorithm>

namespace signcom::anim {

bool MarkerBlendJob::Validate() const {
  const std::size_t n = positions.size();
  return layer_positions.size() == n && layer_valid.size() == n && layer_weights.size() == n &&
         accumulated.size() == n && remaining.size() == n;
}

bool MarkerBlendJob::Run() const {
  if (!Validate()) return false;
  for (std::size_t m = 0; m < positions.size(); ++m) {
    if (layer_valid[m] == 0) continue;
    const float take = std::clamp(layer_weights[m], 0.0f, 1.0f) * remaining[m];
    if (!(take > 0.0f)) continue;
    const float total = accumulated[m] + take;
    if (accumulated[m] <= 0.0f)
      positions[m] = layer_positions[m];
    else
      positions[m] += (layer_positions[m] - positions[m]) * (take / total);
    accumulated[m] = total;
    remaining[m] = std::max(0.0f, remaining[m] - take);
  }
  return true;
}

}  // namespace signcom::anim
