#pragma once
// The humanoid bones of a skeleton, found by convention rather than by a table per file, and the
// direction the body faces. Bones are named as the project's own skeleton names them (the
// *canonical* names, `canonical_bones()`): Hips, Spine, Spine1, Spine2, Neck, Head, LeftEye,
// LeftShoulder, LeftArm, LeftForeArm, LeftHand, LeftHandThumb1..3 (1 is the metacarpal),
// LeftHandIndex0..3 (0 is the metacarpal, 1..3 the phalanges), Middle, Ring, Pinky likewise,
// LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase, and Right* the same.
//
// Conventions tried, in this order (docs/avatar.md, "Rigs"):
//   1. the file's VRM humanoid declaration (VRM 0.x and 1.0 bone names; 0.x's thumb
//      proximal/intermediate/distal are 1.0's metacarpal/proximal/distal);
//   2. three.js's RobotExpressive (its own table: `Hips` there is the corpus's Spine);
//   3. names: namespaces and rig prefixes dropped (`mixamorig:`, `mixamorig1_`, `Bip01`,
//      `J_Bip_`, `DEF-`, `_Armature`), the name split into words, the side read from a
//      Left/Right/L/R word, the part from a list of synonyms (UpperArm/Arm, ForeArm/LowerArm,
//      Thigh/UpLeg/UpperLeg, Calf/Shin/Leg, Clavicle/Shoulder, Pelvis/Hips, ...). The spine is the
//      chain of nodes between Hips and Neck whatever their names. Fingers are ordered by their
//      hierarchy: the first three numbered phalanges are 1..3 (a fourth, the fingertip of Mixamo
//      and Rocketbox rigs, is not a bone of the canonical hand), a metacarpal named so or numbered 0
//      is 0.
// Only a skin's joints are candidates when the avatar has skins (so that a mesh node called
// `h_L_eye` is not taken for the left eye).

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/skeleton.h"
#include "signcom/render/avatar.h"

namespace signcom::render {

// The canonical bone names, parents before children.
std::span<const std::string_view> canonical_bones();

struct HumanoidMap {
  enum class Convention : std::uint8_t { vrm, robot_expressive, names };
  struct Bone {
    std::string canonical;
    int node = kNone;  // index into the named tree (avatar node or skeleton joint)
  };
  Convention convention = Convention::names;
  std::vector<Bone> bones;           // canonical order
  std::vector<std::string> missing;  // canonical bones not found

  // The node of canonical bone `canonical`, or kNone.
  int node(std::string_view canonical) const;
  // Hips, Head, both upper arms and forearms: what a signer cannot do without (a rig without hand
  // bones, as RobotExpressive, moves its palms with the forearms).
  bool has_signing_core() const;
};

std::string_view convention_name(HumanoidMap::Convention c);

// The bones of an avatar (conventions 1 to 3) or of a corpus skeleton (3 only).
HumanoidMap find_humanoid(const Avatar& avatar);
HumanoidMap find_humanoid(const Skeleton& skeleton);

// Which way a body faces and how tall it is, from the rest pose of its bones (world space, Y up).
struct BodyFrame {
  glm::vec3 forward{0.0f, 0.0f, 1.0f};  // horizontal unit vector from the back to the front
  glm::vec3 left{1.0f, 0.0f, 0.0f};     // horizontal unit vector to the body's own left
  glm::vec3 hips{0.0f};                 // positions of the bones (or estimates when missing)
  glm::vec3 neck{0.0f};
  glm::vec3 head{0.0f};
  float shoulder_width = 0.0f;  // distance between the upper arms
  bool from_skeleton = false;   // false: not enough bones, the defaults above
};

// `positions` holds the world positions of the map's nodes (indexed like the tree the map was
// made from). The facing is the cross product of the body's left (left upper arm, shoulder or
// thigh minus the right one) with its up (head minus hips), made horizontal.
BodyFrame body_frame(const HumanoidMap& map, std::span<const glm::vec3> positions);

}  // namespace signcom::render
