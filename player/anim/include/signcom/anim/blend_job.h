#pragma once
// One layer of the paper's blending (Algorithm 1), as a job: spans in and out, owns nothing,
// allocates nothing.
//
// Algorithm 1, per joint j, for the layers of one blender in priority order (highest first):
//   remaining[j] = 1, accumulated[j] = 0                       (before the first layer)
//   for each active layer c with weight w_c[j] (fade x controller weight x per-joint weight):
//     take = w_c[j] * remaining[j]                             (the share c receives)
//     if take > 0:
//       pose[j] = accumulated[j] == 0 ? pose_c[j]
//                                     : slerp(pose[j], pose_c[j], take / (accumulated[j] + take))
//       accumulated[j] += take;  remaining[j] -= take
// So pose[j] is the weighted mean of the layers' poses, each layer weighted by its take, and a layer
// of weight 1 leaves nothing to the layers below it. A blender's result enters its parent as one
// layer with weights accumulated[j]; the root's last layer is the rest pose with weight 1, which
// receives what is left. Translations follow the same fractions with a linear blend. Joints are
// blended four at a time; slerp agrees with the scalar formula to within 1e-6 per component.

#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace signcom::anim {

struct BlendLayerJob {
  // The layer's local pose and per-joint weights in [0, 1], one per joint.
  std::span<const glm::quat> layer_rotations;
  std::span<const glm::vec3> layer_translations;
  std::span<const float> layer_weights;
  // The blender's accumulation, read and written: pose, accumulated and remaining weight per joint.
  std::span<glm::quat> rotations;
  std::span<glm::vec3> translations;
  std::span<float> accumulated;
  std::span<float> remaining;
  // Each layer weight is layer_weights[j] * weight_scale (the controller's or blender's weight), so
  // that callers need not scale the mask themselves.
  float weight_scale = 1.0f;

  // True when every span has the same, non-zero size.
  bool Validate() const;
  // Blends the layer in; false (and nothing written) when Validate() fails.
  bool Run() const;
};

// Sets an accumulation to its start state (remaining 1, accumulated 0); the pose is left as is.
void reset_accumulation(std::span<float> accumulated, std::span<float> remaining);

}  // namespace signcom::anim
