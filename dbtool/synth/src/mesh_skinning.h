#pragma once
// Skin weights for the sample avatar's primitives: rigid binding to one joint, or a smooth blend
// of the nearest bones, where each joint's bone is the segment from the joint to its main child.

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh_builder.h"
#include "signcom/core/skeleton.h"

namespace signcom::synth::mesh {

// Bind-pose bones of a skeleton in model space (centimetres).
struct Bones {
  std::vector<glm::vec3> head;  // joint position
  std::vector<glm::vec3> tail;  // main child's position (or end site; == head for a leaf)
};

// The main child of a joint is its only child; for several children: Hips -> Spine, Spine* -> Neck,
// *Hand -> *HandMiddle1 (the knuckle), else the joint's end site, else its first child.
Bones make_bones(const Skeleton& skeleton);

// Every vertex of `prim` fully bound to `joint`.
void skin_rigid(Primitive& prim, std::uint16_t joint);

// A joint that may influence a primitive's vertices. Distances to its bone are measured after
// scaling the offset from the bone per axis by `scale` (e.g. (0.15, 1, 0.15) for a spine joint:
// mostly the height matters, not how far out the torso's surface lies).
struct Influence {
  std::uint16_t joint;
  glm::vec3 scale{1.0f};
};

// Each vertex bound to at most four of `influences`: weight_j = exp(-(d_j - d_min) / falloff) with
// d_j the scaled distance to joint j's bone, the four largest kept and normalised to sum to 1.
void skin_smooth(Primitive& prim, const Bones& bones, std::span<const Influence> influences, float falloff);

}  // namespace signcom::synth::mesh
