#pragma once
// The pose of an avatar: one local transform per node and the morph weights of every mesh,
// sized once for an avatar; the per-frame functions below never allocate.

#include <span>
#include <vector>

#include <glm/mat4x4.hpp>

#include "signcom/render/avatar.h"

namespace signcom::render {

struct AvatarPose {
  std::vector<Transform> locals;            // one per avatar node
  std::vector<std::vector<float>> weights;  // per mesh, one per morph target

  // A pose at the avatar's rest transforms and default weights.
  static AvatarPose rest(const Avatar& avatar);
  // Resets to rest without allocating (the pose must have been made for `avatar`).
  void reset(const Avatar& avatar);
};

// World (model-space) matrices of all nodes; `out.size()` must equal the node count.
void world_matrices(const Avatar& avatar, const AvatarPose& pose, std::span<glm::mat4> out);

// Joint matrices of skin `skin`: world(joint) * inverse_bind (glTF: the skinned node's own transform
// is ignored). `out.size()` must equal the skin's joint count.
void joint_matrices(const Avatar& avatar, int skin, std::span<const glm::mat4> world,
                    std::span<glm::mat4> out);

// Writes the values of animation `animation` at `time` seconds (clamped to [0, duration]) into the
// channels' nodes and meshes of `pose`; what the animation does not animate is left as it is.
void sample_animation(const Avatar& avatar, int animation, float time, AvatarPose& pose);

}  // namespace signcom::render
