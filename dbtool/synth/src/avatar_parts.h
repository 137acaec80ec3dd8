#pragma once
// The sample avatar's parts, built in model space (centimetres, bind pose) and skinned to the
// signer skeleton. Internal to signcom::synth.

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh_builder.h"
#include "mesh_skinning.h"
#include "signcom/core/skeleton.h"

namespace signcom::synth::avatar {

// A primitive with one morph target per ARKit blendshape: target_positions[k][v] and
// target_normals[k][v] are the deltas of vertex v under blendshape k at weight 1.
struct MorphPrimitive {
  mesh::Primitive prim;
  std::vector<std::vector<glm::vec3>> target_positions;
  std::vector<std::vector<glm::vec3>> target_normals;
};

// A glTF mesh: its name and primitives; morph primitives only in the head.
struct MeshPart {
  std::string name;
  std::vector<mesh::Primitive> primitives;
  std::vector<MorphPrimitive> morph_primitives;
};

// Face skin, mouth cavity and brows, skinned rigidly to Head, with the face rig's targets.
MeshPart build_head(const Skeleton& skeleton, const mesh::Bones& bones);
// Eyeballs (sclera, iris, pupil), each skinned rigidly to LeftEye/RightEye.
MeshPart build_eyes(const Skeleton& skeleton, const mesh::Bones& bones);
// A hair cap over the skull, skinned rigidly to Head.
MeshPart build_hair(const Skeleton& skeleton, const mesh::Bones& bones);
// Neck, torso, arms, hands with separate phalanges, legs and shoes, smoothly skinned.
MeshPart build_body(const Skeleton& skeleton, const mesh::Bones& bones);

// Index of the joint `name`; asserts that it exists (the skeleton is our own).
std::uint16_t joint_index(const Skeleton& skeleton, std::string_view name);

}  // namespace signcom::synth::avatar
