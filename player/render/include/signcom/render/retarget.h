#pragma once
// Retargeting: a corpus pose (local rotations and translations of a signcom::Skeleton, in the
// corpus's units) -> the local transforms of an avatar's nodes, through a rig map of joint names.
//
// Rest-pose differences are handled in world space: with Wc the corpus joint's world rotation in
// the pose (its bind pose has identity local rotations: a T-pose), Ga the avatar node's rest world
// rotation, Y the turn about the vertical that makes the avatar's rest facing the corpus's (an
// avatar facing -Z, as VRM 0.x ones do, against a corpus facing +Z: half a turn; body_frame() in
// humanoid.h finds both facings from the skeletons) and C the rotation that turns the avatar's rest
// bone direction, turned by Y, onto the corpus's bind bone direction, the avatar node's world
// rotation is Y^-1 * Wc * C * Y * Ga: the avatar signs facing where it faces at rest. For an
// avatar built on the corpus skeleton (the bundled signer) Y, C and Ga are identities and the local
// rotations are copied. The root's translation follows the corpus root's displacement from its
// bind offset, turned by Y^-1, converted to metres and scaled by the ratio of hip heights. Other
// nodes keep their rest translations (the avatar's own bone lengths). Face weights go to morph
// targets through FaceBinding (face_binding.h).

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/error.h"
#include "signcom/core/skeleton.h"
#include "signcom/render/avatar.h"
#include "signcom/render/face_binding.h"
#include "signcom/render/pose.h"

namespace signcom::render {

struct RigMapEntry {
  std::string corpus;       // joint name in the corpus skeleton
  std::string avatar;       // node name in the avatar
  int avatar_node = kNone;  // the node itself when known (names may repeat); else found by name
};

struct RigMap {
  std::vector<RigMapEntry> entries;

  // Every corpus joint to the avatar node of the same name.
  static RigMap same_names(const Skeleton& corpus);
  // By convention (humanoid.h): the corpus's and the avatar's bones are both named canonically
  // (find_humanoid) and joined. ErrorCode::not_found when the avatar lacks a bone a signer
  // needs (hips, head, upper arms, forearms); the message lists them.
  static Result<RigMap> guess(const Skeleton& corpus, const Avatar& avatar);
};

struct RetargetOptions {
  float corpus_unit_in_metres = 0.01f;  // centimetres
  bool align_rest_directions = true;    // compute C (else C = identity)
  bool root_translation = true;
  bool align_facing = true;  // compute Y (else Y = identity)
};

struct RetargetReport {
  std::vector<std::string> mapped;             // "corpus -> avatar"
  std::vector<std::string> corpus_unmapped;    // corpus joints with no avatar node
  std::vector<std::string> missing_in_avatar;  // rig-map entries whose avatar node does not exist
  float facing_turn_deg = 0.0f;                // Y: the avatar's rest facing turned onto the corpus's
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
  std::vector<int> node_source_;         // per avatar node: corpus joint or -1
  std::vector<glm::quat> correction_;    // per avatar node: C * Ga
  std::vector<glm::quat> corpus_world_;  // scratch, per corpus joint
  std::vector<glm::quat> avatar_world_;  // scratch, per avatar node
  int root_node_ = kNone;
  glm::mat3 root_parent_inverse_{1.0f};               // world -> root's parent space (rest)
  glm::quat facing_inverse_{1.0f, 0.0f, 0.0f, 0.0f};  // Y^-1
  float root_scale_ = 0.01f;
  RetargetOptions options_;
  RetargetReport report_;
};

}  // namespace signcom::render
