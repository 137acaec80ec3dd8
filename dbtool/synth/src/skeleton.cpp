// The sample signer's skeleton (see skeleton.h): 62 joints, centimetres, Y up, facing +Z, T-pose.
// The signer's left is +X (facing +Z with Y up in a right-handed frame). In the bind pose the arms
// lie along +-X with the palms down (-Y) and the thumbs forward (+Z).

#include "signcom/synth/skeleton.h"

#include <string>
#include <string_view>

namespace signcom::synth {
namespace {

// Adds a joint under `parent` and returns its index.
std::int16_t add_joint(Skeleton& s, std::string name, std::int16_t parent, glm::vec3 offset, BodyPart part) {
  s.names.push_back(std::move(name));
  s.parents.push_back(parent);
  s.offsets.push_back(offset);
  s.parts.push_back(part);
  return static_cast<std::int16_t>(s.names.size() - 1);
}

void add_end_site(Skeleton& s, std::int16_t parent, glm::vec3 offset) {
  s.end_sites.push_back({parent, offset});
}

struct FingerShape {
  std::string_view name;
  bool metacarpal;      // true: a "0" joint from the wrist to the knuckle
  glm::vec3 base;       // offset of the first joint from the Hand joint (left hand, +X side)
  glm::vec3 knuckle;    // offset of joint 1 from joint 0 (unused without a metacarpal)
  glm::vec3 direction;  // unit direction of the phalanges (left hand)
  float lengths[3];     // phalanx lengths along `direction`: 1->2, 2->3, 3->tip
};

// Left-hand finger layout; the right hand mirrors X.
constexpr FingerShape kFingers[] = {
    {"Thumb", false, {2.0f, -0.8f, 2.5f}, {0.0f, 0.0f, 0.0f}, {0.8f, -0.2f, 0.5657f}, {4.0f, 3.2f, 2.6f}},
    {"Index", true, {1.5f, 0.0f, 1.6f}, {8.0f, 0.0f, 0.6f}, {1.0f, 0.0f, 0.0f}, {4.2f, 2.5f, 2.0f}},
    {"Middle", true, {1.5f, 0.0f, 0.4f}, {8.3f, 0.0f, 0.1f}, {1.0f, 0.0f, 0.0f}, {4.6f, 2.8f, 2.1f}},
    {"Ring", true, {1.5f, 0.0f, -0.8f}, {7.8f, 0.0f, -0.5f}, {1.0f, 0.0f, 0.0f}, {4.3f, 2.6f, 2.0f}},
    {"Pinky", true, {1.4f, 0.0f, -1.8f}, {7.0f, 0.0f, -0.9f}, {1.0f, 0.0f, 0.0f}, {3.4f, 2.2f, 1.8f}},
};

void add_arm(Skeleton& s, std::int16_t chest, bool left) {
  const std::string side = left ? "Left" : "Right";
  const float sx = left ? 1.0f : -1.0f;
  const BodyPart upper = left ? BodyPart::LeftUpper : BodyPart::RightUpper;
  const BodyPart fingers = left ? BodyPart::LeftFingers : BodyPart::RightFingers;
  const auto mirror = [sx](glm::vec3 v) { return glm::vec3(sx * v.x, v.y, v.z); };

  const std::int16_t shoulder = add_joint(s, side + "Shoulder", chest, mirror({3.0f, 11.0f, 0.0f}), upper);
  const std::int16_t arm = add_joint(s, side + "Arm", shoulder, mirror({15.0f, 0.0f, 0.0f}), upper);
  const std::int16_t forearm = add_joint(s, side + "ForeArm", arm, mirror({28.0f, 0.0f, 0.0f}), upper);
  const std::int16_t hand = add_joint(s, side + "Hand", forearm, mirror({25.0f, 0.0f, 0.0f}), upper);
  for (const FingerShape& f : kFingers) {
    const std::string prefix = side + "Hand" + std::string(f.name);
    std::int16_t parent = hand;
    glm::vec3 first = f.base;
    if (f.metacarpal) {
      parent = add_joint(s, prefix + "0", hand, mirror(f.base), fingers);
      first = f.knuckle;
    }
    const std::int16_t j1 = add_joint(s, prefix + "1", parent, mirror(first), fingers);
    const std::int16_t j2 = add_joint(s, prefix + "2", j1, mirror(f.direction * f.lengths[0]), fingers);
    const std::int16_t j3 = add_joint(s, prefix + "3", j2, mirror(f.direction * f.lengths[1]), fingers);
    add_end_site(s, j3, mirror(f.direction * f.lengths[2]));
  }
}

void add_leg(Skeleton& s, std::int16_t hips, bool left) {
  const std::string side = left ? "Left" : "Right";
  const float sx = left ? 1.0f : -1.0f;
  const std::int16_t up = add_joint(s, side + "UpLeg", hips, {sx * 9.0f, -6.0f, 0.0f}, BodyPart::LowerBody);
  const std::int16_t leg = add_joint(s, side + "Leg", up, {0.0f, -43.0f, 0.0f}, BodyPart::LowerBody);
  const std::int16_t foot = add_joint(s, side + "Foot", leg, {0.0f, -42.0f, 0.0f}, BodyPart::LowerBody);
  const std::int16_t toe = add_joint(s, side + "ToeBase", foot, {0.0f, -7.0f, 13.0f}, BodyPart::LowerBody);
  add_end_site(s, toe, {0.0f, 0.0f, 6.0f});
}

}  // namespace

Skeleton make_signer_skeleton() {
  Skeleton s;
  const std::int16_t hips = add_joint(s, "Hips", kNoParent, {0.0f, 98.0f, 0.0f}, BodyPart::LowerBody);
  const std::int16_t spine = add_joint(s, "Spine", hips, {0.0f, 8.0f, 0.0f}, BodyPart::Spine);
  const std::int16_t spine1 = add_joint(s, "Spine1", spine, {0.0f, 10.0f, 0.0f}, BodyPart::Spine);
  const std::int16_t spine2 = add_joint(s, "Spine2", spine1, {0.0f, 10.0f, 0.0f}, BodyPart::Spine);
  const std::int16_t neck = add_joint(s, "Neck", spine2, {0.0f, 16.0f, 0.0f}, BodyPart::Head);
  const std::int16_t head = add_joint(s, "Head", neck, {0.0f, 10.0f, 1.0f}, BodyPart::Head);
  const std::int16_t leye = add_joint(s, "LeftEye", head, {3.2f, 8.0f, 8.5f}, BodyPart::Head);
  add_end_site(s, leye, {0.0f, 0.0f, 1.2f});
  const std::int16_t reye = add_joint(s, "RightEye", head, {-3.2f, 8.0f, 8.5f}, BodyPart::Head);
  add_end_site(s, reye, {0.0f, 0.0f, 1.2f});
  // End sites are listed in the order a depth-first BVH writes them (a joint's children first).
  add_end_site(s, head, {0.0f, 18.0f, 0.0f});
  add_arm(s, spine2, true);
  add_arm(s, spine2, false);
  add_leg(s, hips, true);
  add_leg(s, hips, false);
  return s;
}

}  // namespace signcom::synth
