#pragma once
// Retargeting: a corpus pose (local rotations and translations of a signcom::Skeleton, in the
// corpus's units) -> the local transforms of an avatar's nodes, through a rig map of joint names.
//
// Rest-pose differences are handled in world space: with Wc the corpus joint's world rotation in
// the pose (its bind pose has identity local rotations: a T-pose), Ga the avatar node's rest world
// rotation and C the rotation that turns the avatar's rest bone direction onto the corpus's bind
// bone direction, the avatar node's world rotation is Wc * C * Ga. For an avatar built on the
// corpus skeleton (the bundled signer) C and Ga are identities and the local rotations are copied.
// The root's translation follows the corpus root's displacement from its bind offset, converted to
// metres and scaled by the ratio of hip heights. Other nodes keep their rest translations (the
// avatar's own bone lengths). Face weights go to morph targets by ARKit name (FaceBinding).

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/error.h"
#include "signcom/core/skeleton.h"
#include "signcom/render/avatar.h"
#include "signcom/render/pose.h"

namespace signcom::render {

struct RigMapEntry {
  std::string corpus;  // joint name in the corpus skeleton
  std::string avatar;  // node name in the avatar
};

struct RigMap {
  std::vector<RigMapEntry> entries;

  // Every corpus joint to the avatar node of the same name.
  static RigMap same_names(const Skeleton& corpus);
  // The table for three.js's RobotExpressive.glb (docs/rendering.md lists it): 43 joints, no hand
  // joint (the palms hang from LowerArm), two phalanges per finger, no pinky, no eyes.
  static RigMap robot_expressive();
  // same_names when at least half of the corpus joints exist by name in the avatar, else
  // robot_expressive when the avatar has its node names, else an error (ErrorCode::not_found).
  static Result<RigMap> guess(const Skeleton& corpus, const Avatar& avatar);
};

struct RetargetOptions {
  float corpus_unit_in_metres = 0.01f;  // centimetres
  bool align_rest_directions = true;    // compute C (else C = identity)
  bool root_translation = true;
};

struct RetargetReport {
  std::vector<std::string> mapped;            // "corpus -> avatar"
  std::vector<std::string> corpus_unmapped;   // corpus joints with no avatar node
  std::vector<std::string> missing_in_avatar; // rig-map entries whose avatar node does not exist
};

class Retargeter {
 public:
  // ErrorCode::not_found when no corpus root (joint 0) or no joint at all maps; mismatch when the
  // skeleton is invalid.
  static Result<Retargeter> create(const Skeleton& corpus, const Avatar& avatar, const RigMap& map,
                                   const RetargetOptions& options = {});

  // Writes the mapped nodes' local rotations (and the root's translation) into `pose`; other nodes
  // get their rest rotation. Spans hold one entry per corpus joint. No allocation.
  void apply(std::span<const glm::quat> rotations, std::span<const glm::vec3> translations, AvatarPose& pose);

  const RetargetReport& report() const { return report_; }

 private:
  const Avatar* avatar_ = nullptr;
  std::vector<std::int16_t> corpus_parents_;
  std::vector<glm::vec3> corpus_bind_offsets_;
  std::vector<int> node_source_;          // per avatar node: corpus joint or -1
  std::vector<glm::quat> correction_;     // per avatar node: C * Ga
  std::vector<glm::quat> corpus_world_;   // scratch, per corpus joint
  std::vector<glm::quat> avatar_world_;   // scratch, per avatar node
  int root_node_ = kNone;
  glm::mat3 root_parent_inverse_{1.0f};   // world -> root's parent space (rest)
  float root_scale_ = 0.01f;
  RetargetOptions options_;
  RetargetReport report_;
};

// ARKit-named blendshape weights -> morph targets of every mesh with a target of that name.
class FaceBinding {
 public:
  // `names[i]` is the name of weight i in apply()'s input.
  static FaceBinding create(const Avatar& avatar, std::span<const std::string> names);
  // Writes weights into `pose` (weights.size() == names.size()); no allocation.
  void apply(std::span<const float> weights, AvatarPose& pose) const;
  // Names that no mesh of the avatar has (what the avatar lacks).
  const std::vector<std::string>& missing() const { return missing_; }

 private:
  struct Target {
    std::uint32_t input;
    std::uint32_t mesh;
    std::uint32_t target;
  };
  std::vector<Target> targets_;
  std::vector<std::string> missing_;
};

}  // namespace signcom::render
