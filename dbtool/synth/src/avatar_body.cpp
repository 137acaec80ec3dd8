// The sample avatar's body: a solid, friendly build (broad shoulders, full chest, a slightly
// rounded belly, thick limbs) in a long-sleeved top with a roll collar, trousers and shoes, with
// bare neck, wrists and large, chunky hands. Every finger phalanx is its own
// capsule bound to its joint; everything else blends its nearest bones smoothly.

#include <cmath>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "avatar_parts.h"

namespace signcom::synth::avatar {
namespace {

using mesh::Influence;
using mesh::Primitive;
using mesh::Ring;

constexpr glm::vec3 kX{1.0f, 0.0f, 0.0f};
constexpr glm::vec3 kY{0.0f, 1.0f, 0.0f};
constexpr glm::vec3 kZ{0.0f, 0.0f, 1.0f};
constexpr glm::vec3 kSpineScale{0.15f, 1.0f, 0.15f};

// A horizontal cross-section of the torso: height, half width (x), half depth (z), centre z.
struct Section {
  float y, width, depth, z;
};

// Rings travelling up +Y (outside = away from the Y axis).
std::vector<Ring> vertical_rings(const std::vector<Section>& sections, float exponent) {
  std::vector<Ring> rings;
  for (const Section& s : sections) rings.push_back({{0.0f, s.y, s.z}, kZ, kX, s.depth, s.width, exponent});
  return rings;
}

void append_to(Primitive& dst, const Primitive& src) {
  if (dst.positions.empty()) {
    const std::string material = dst.material;
    dst = src;
    dst.material = material;
  } else {
    dst.append(src);
  }
}

Primitive torso(const Skeleton& sk, const mesh::Bones& bones) {
  const std::vector<Section> sections = {
      {97.0f, 19.0f, 13.0f, 0.6f},  {102.0f, 19.4f, 13.9f, 1.3f}, {108.0f, 20.0f, 14.8f, 2.0f},
      {114.0f, 20.8f, 14.9f, 1.9f}, {120.0f, 21.6f, 14.2f, 1.4f}, {126.0f, 22.0f, 13.3f, 0.9f},
      {131.0f, 21.8f, 12.2f, 0.4f}, {135.0f, 20.2f, 10.9f, 0.0f}, {138.5f, 16.8f, 9.4f, 0.0f},
      {141.0f, 11.0f, 7.7f, 0.0f},  {142.3f, 7.0f, 6.2f, 0.2f},
  };
  Primitive p = mesh::loft(vertical_rings(sections, 2.6f), 40, -1.0f, 0.6f);
  const Influence inf[] = {{joint_index(sk, "Hips"), kSpineScale},   {joint_index(sk, "Spine"), kSpineScale},
                           {joint_index(sk, "Spine1"), kSpineScale}, {joint_index(sk, "Spine2"), kSpineScale},
                           {joint_index(sk, "Neck"), kSpineScale},   {joint_index(sk, "LeftShoulder")},
                           {joint_index(sk, "RightShoulder")}};
  mesh::skin_smooth(p, bones, inf, 3.0f);
  return p;
}

Primitive pelvis(const Skeleton& sk, const mesh::Bones& bones) {
  const std::vector<Section> sections = {
      {80.0f, 7.5f, 6.5f, 0.0f},   {82.5f, 14.0f, 10.4f, 0.0f}, {86.5f, 17.8f, 12.2f, 0.2f},
      {92.0f, 19.0f, 12.6f, 0.4f}, {97.0f, 18.6f, 12.5f, 0.6f}, {103.0f, 18.4f, 13.1f, 1.2f},
  };
  Primitive p = mesh::loft(vertical_rings(sections, 2.4f), 40, 0.5f, 0.3f);
  const Influence inf[] = {{joint_index(sk, "Hips"), {0.2f, 1.0f, 0.2f}},
                           {joint_index(sk, "Spine"), kSpineScale},
                           {joint_index(sk, "LeftUpLeg")},
                           {joint_index(sk, "RightUpLeg")}};
  mesh::skin_smooth(p, bones, inf, 2.5f);
  return p;
}

// A short, thick neck: the skeleton's neck is long, so a roll collar (collar()) hides its lower half
// and the tube is as wide as the jaw allows.
Primitive neck(const Skeleton& sk, const mesh::Bones& bones) {
  std::vector<Ring> rings;
  for (int k = 0; k <= 6; ++k) {
    const float t = static_cast<float>(k) / 6.0f;
    rings.push_back({{0.0f, 136.0f + 19.0f * t, 1.2f * t}, kZ, kX, 6.0f - 0.6f * t, 6.5f - 0.9f * t});
  }
  Primitive p = mesh::loft(rings, 32, 0.5f, 0.5f);
  const Influence inf[] = {
      {joint_index(sk, "Spine2"), kSpineScale}, {joint_index(sk, "Neck")}, {joint_index(sk, "Head")}};
  mesh::skin_smooth(p, bones, inf, 2.5f);
  return p;
}

// A soft roll collar (shirt material) around the base of the neck, rolled in at the top so that it
// meets the neck without a visible gap.
Primitive collar(const Skeleton& sk, const mesh::Bones& bones) {
  constexpr float kSections[][4] = {{136.5f, 9.4f, 8.6f, 0.0f}, {139.0f, 9.2f, 8.6f, 0.1f},
                                    {141.8f, 8.6f, 8.1f, 0.3f}, {144.2f, 7.7f, 7.3f, 0.5f},
                                    {145.6f, 6.9f, 6.6f, 0.6f}, {146.2f, 6.1f, 5.9f, 0.6f}};
  std::vector<Section> sections;
  for (const auto& [y, w, d, z] : kSections) sections.push_back({y, w, d, z});
  Primitive p = mesh::loft(vertical_rings(sections, 2.0f), 40, -1.0f, -1.0f);
  const Influence inf[] = {{joint_index(sk, "Spine2"), kSpineScale}, {joint_index(sk, "Neck"), kSpineScale}};
  mesh::skin_smooth(p, bones, inf, 2.5f);
  return p;
}

struct ArmParts {
  Primitive sleeve, skin;
};

ArmParts arm(const Skeleton& sk, const mesh::Bones& bones, bool left) {
  const std::string side = left ? "Left" : "Right";
  const float s = left ? 1.0f : -1.0f;
  const glm::vec3 shoulder = bones.head[joint_index(sk, side + "Arm")];
  const glm::vec3 hand_pos = bones.head[joint_index(sk, side + "Hand")];
  // Radius by distance from the body's centre line (x), up to the cuff just before the wrist.
  constexpr float kProfile[][2] = {{11.0f, 7.4f}, {14.0f, 7.7f}, {18.0f, 7.5f}, {24.0f, 7.0f},
                                   {32.0f, 6.4f}, {40.0f, 5.9f}, {46.0f, 5.7f}, {52.0f, 5.4f},
                                   {60.0f, 5.0f}, {66.0f, 4.7f}, {69.5f, 4.6f}};
  std::vector<Ring> rings;
  for (const auto& [x, r] : kProfile) {
    const glm::vec3 c{s * x, shoulder.y, shoulder.z};
    rings.push_back(left ? Ring{c, kY, kZ, r, 0.95f * r} : Ring{c, kZ, kY, 0.95f * r, r});
  }
  ArmParts out;
  out.sleeve = mesh::loft(rings, 32, 1.0f, 0.4f);
  const Influence arm_inf[] = {{joint_index(sk, side + "Shoulder")},
                               {joint_index(sk, side + "Arm")},
                               {joint_index(sk, side + "ForeArm")},
                               {joint_index(sk, side + "Hand")}};
  mesh::skin_smooth(out.sleeve, bones, arm_inf, 1.8f);

  // Wrist and palm (skin).
  Primitive wrist = mesh::capsule(hand_pos - kX * (s * 4.0f), hand_pos + kX * (s * 1.5f), 3.1f, 3.1f, 20, 3);
  mesh::skin_smooth(wrist, bones, arm_inf, 1.2f);
  Primitive palm =
      mesh::superellipsoid(hand_pos + glm::vec3(s * 5.2f, -0.1f, -0.3f), {5.8f, 1.7f, 3.7f}, 3.0f, 10, 24);
  std::vector<Influence> palm_inf = {{joint_index(sk, side + "Hand")},
                                     {joint_index(sk, side + "HandThumb1")}};
  for (const char* f : {"Index", "Middle", "Ring", "Pinky"}) {
    palm_inf.push_back({joint_index(sk, side + "Hand" + f + "0")});
  }
  mesh::skin_smooth(palm, bones, palm_inf, 0.8f);
  append_to(out.skin, wrist);
  append_to(out.skin, palm);

  // Fingers: one chunky capsule per phalanx, bound to its joint. The skeleton's knuckles are closer
  // than two finger widths, so each finger's capsules are spread sideways (`spread`, along Z: the
  // hand's width in the bind pose, thumb forward) to leave a clear gap between neighbours.
  struct Finger {
    const char* name;
    float radius;
    float spread;
  };
  constexpr Finger kFingers[] = {{"Thumb", 1.15f, 0.0f},
                                 {"Index", 0.93f, 0.4f},
                                 {"Middle", 0.96f, 0.0f},
                                 {"Ring", 0.9f, -0.35f},
                                 {"Pinky", 0.8f, -0.75f}};
  constexpr float kTaper[] = {1.0f, 0.94f, 0.88f, 0.84f};
  for (const Finger& f : kFingers) {
    for (int k = 1; k <= 3; ++k) {
      const std::uint16_t j = joint_index(sk, side + "Hand" + f.name + std::to_string(k));
      const glm::vec3 spread = kZ * f.spread;
      Primitive phalanx = mesh::capsule(bones.head[j] + spread, bones.tail[j] + spread,
                                        f.radius * kTaper[k - 1], f.radius * kTaper[k], 12, 2);
      mesh::skin_rigid(phalanx, j);
      append_to(out.skin, phalanx);
    }
  }
  return out;
}

struct LegParts {
  Primitive trouser, shoe;
};

LegParts leg(const Skeleton& sk, const mesh::Bones& bones, bool left) {
  const std::string side = left ? "Left" : "Right";
  const glm::vec3 hip = bones.head[joint_index(sk, side + "UpLeg")];
  const glm::vec3 foot = bones.head[joint_index(sk, side + "Foot")];
  constexpr float kProfile[][3] = {{95.0f, 9.6f, 10.4f}, {88.0f, 9.3f, 10.0f}, {78.0f, 8.6f, 9.2f},
                                   {66.0f, 7.9f, 8.4f},  {56.0f, 7.3f, 7.6f},  {49.0f, 7.0f, 7.3f},
                                   {42.0f, 6.9f, 7.3f},  {34.0f, 6.6f, 7.0f},  {24.0f, 6.0f, 6.2f},
                                   {14.0f, 5.6f, 5.8f},  {9.0f, 5.6f, 5.8f}};
  std::vector<Ring> rings;
  for (const auto& [y, rx, rz] : kProfile) rings.push_back({{hip.x, y, 0.0f}, kX, kZ, rx, rz});
  LegParts out;
  out.trouser = mesh::loft(rings, 32, 0.5f, 0.5f);
  const Influence inf[] = {{joint_index(sk, "Hips"), {0.2f, 1.0f, 0.2f}},
                           {joint_index(sk, side + "UpLeg")},
                           {joint_index(sk, side + "Leg")},
                           {joint_index(sk, side + "Foot")}};
  mesh::skin_smooth(out.trouser, bones, inf, 2.0f);
  out.shoe = mesh::superellipsoid({foot.x, 4.6f, 6.5f}, {6.2f, 4.6f, 12.6f}, 2.6f, 12, 28);
  const Influence shoe_inf[] = {
      {joint_index(sk, side + "Leg")}, {joint_index(sk, side + "Foot")}, {joint_index(sk, side + "ToeBase")}};
  mesh::skin_smooth(out.shoe, bones, shoe_inf, 1.5f);
  return out;
}

}  // namespace

MeshPart build_body(const Skeleton& skeleton, const mesh::Bones& bones) {
  Primitive skin;
  skin.material = "skin";
  Primitive shirt;
  shirt.material = "shirt";
  Primitive trousers;
  trousers.material = "trousers";
  Primitive shoes;
  shoes.material = "shoes";
  append_to(skin, neck(skeleton, bones));
  append_to(shirt, torso(skeleton, bones));
  append_to(shirt, collar(skeleton, bones));
  for (bool left : {true, false}) {
    ArmParts a = arm(skeleton, bones, left);
    append_to(shirt, a.sleeve);
    append_to(skin, a.skin);
    LegParts l = leg(skeleton, bones, left);
    append_to(trousers, l.trouser);
    append_to(shoes, l.shoe);
  }
  append_to(trousers, pelvis(skeleton, bones));
  MeshPart part;
  part.name = "SignerBody";
  part.primitives = {std::move(skin), std::move(shirt), std::move(trousers), std::move(shoes)};
  return part;
}

}  // namespace signcom::synth::avatar
