#pragma once
// Algorithm 1 (see blend_job.h) for face-marker positions: one layer of markers with per-marker
// weights, blended into an accumulation, skipping the markers the layer marks invalid.

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

namespace signcom::anim {

struct MarkerBlendJob {
  // The layer's positions, validity (0 = no sample) and weights in [0, 1], one per marker.
  std::span<const glm::vec3> layer_positions;
  std::span<const std::uint8_t> layer_valid;
  std::span<const float> layer_weights;
  // The accumulation, read and written.
  std::span<glm::vec3> positions;
  std::span<float> accumulated;
  std::span<float> remaining;

  // True when every span has the same size.
  bool Validate() const;
  bool Run() const;
};

}  // namespace signcom::anim
