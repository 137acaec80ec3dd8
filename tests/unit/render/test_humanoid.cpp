// Rigs by convention (humanoid.h), facing, face bindings (face_binding.h) and --describe-avatar's
// text (describe.h), on the project's avatars and on synthetic rigs named as other tools name them.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <fstream>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "signcom/import/bvh.h"
#include "signcom/render/avatar.h"
#include "signcom/render/describe.h"
#include "signcom/render/face_binding.h"
#include "signcom/render/humanoid.h"
#include "signcom/render/pose.h"
#include "signcom/render/retarget.h"
#include "signcom/synth/face_rig.h"
#include "signcom/synth/skeleton.h"

namespace signcom::render {
namespace {

const std::string kData = SIGNCOM_TEST_DATA;
const std::string kSigner = std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatar/signer.glb";
const std::string kValid = std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatars/VALID_White_F_1_Casual.glb";
const std::string kGodette = kData + "/gltf/Godette_vrm_v4.vrm";
const std::string kRobot = kData + "/gltf/RobotExpressive.glb";

// A node-only avatar; `parent` names a node added before (empty: a root).
struct RigBuilder {
  Avatar a;
  RigBuilder& add(const std::string& name, const std::string& parent = "") {
    AvatarNode n;
    n.name = name;
    n.parent = parent.empty() ? kNone : a.find_node(parent);
    EXPECT_TRUE(parent.empty() || n.parent != kNone) << parent;
    n.rest.translation = glm::vec3(0.0f, 0.1f, 0.0f);
    a.nodes.push_back(n);
    return *this;
  }
  // A chain of `names` under `parent`.
  RigBuilder& chain(const std::string& parent, const std::vector<std::string>& names) {
    std::string p = parent;
    for (const std::string& n : names) {
      add(n, p);
      p = n;
    }
    return *this;
  }
};

std::string node_of(const Avatar& a, const HumanoidMap& h, const std::string& bone) {
  const int n = h.node(bone);
  return n == kNone ? "(none)" : a.nodes[static_cast<std::size_t>(n)].name;
}

std::vector<std::string> arkit_names() {
  std::vector<std::string> names;
  for (std::string_view n : synth::arkit_blendshape_names()) names.emplace_back(n);
  return names;
}

TEST(Humanoid, TheProjectSkeletonIsCanonical) {
  const Skeleton sk = synth::make_signer_skeleton();
  const HumanoidMap h = find_humanoid(sk);
  EXPECT_TRUE(h.missing.empty());
  ASSERT_EQ(h.bones.size(), canonical_bones().size());
  for (const HumanoidMap::Bone& b : h.bones)
    EXPECT_EQ(sk.names[static_cast<std::size_t>(b.node)], b.canonical);
  auto signer = load_avatar(kSigner);
  ASSERT_TRUE(signer) << signer.error().to_string();
  const HumanoidMap hs = find_humanoid(*signer);
  EXPECT_EQ(hs.convention, HumanoidMap::Convention::names);
  EXPECT_TRUE(hs.missing.empty());
  for (const HumanoidMap::Bone& b : hs.bones) EXPECT_EQ(node_of(*signer, hs, b.canonical), b.canonical);
}

TEST(Humanoid, MixamoNamesWithPrefixAndFingertips) {
  RigBuilder r;
  r.add("Armature").add("mixamorig:Hips", "Armature");
  r.chain("mixamorig:Hips", {"mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2", "mixamorig:Neck",
                             "mixamorig:Head", "mixamorig:HeadTop_End"});
  for (const std::string side : {"Left", "Right"}) {
    const std::string p = "mixamorig:" + side;
    r.chain("mixamorig:Spine2", {p + "Shoulder", p + "Arm", p + "ForeArm", p + "Hand"});
    for (const std::string f : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
      r.chain(p + "Hand",
              {p + "Hand" + f + "1", p + "Hand" + f + "2", p + "Hand" + f + "3", p + "Hand" + f + "4"});
    r.chain("mixamorig:Hips", {p + "UpLeg", p + "Leg", p + "Foot", p + "ToeBase", p + "Toe_End"});
  }
  const HumanoidMap h = find_humanoid(r.a);
  EXPECT_TRUE(h.has_signing_core());
  EXPECT_EQ(node_of(r.a, h, "Hips"), "mixamorig:Hips");
  EXPECT_EQ(node_of(r.a, h, "Spine"), "mixamorig:Spine");
  EXPECT_EQ(node_of(r.a, h, "Spine1"), "mixamorig:Spine1");
  EXPECT_EQ(node_of(r.a, h, "Spine2"), "mixamorig:Spine2");
  EXPECT_EQ(node_of(r.a, h, "Head"), "mixamorig:Head");
  EXPECT_EQ(node_of(r.a, h, "RightForeArm"), "mixamorig:RightForeArm");
  EXPECT_EQ(node_of(r.a, h, "LeftHandThumb1"), "mixamorig:LeftHandThumb1");
  EXPECT_EQ(node_of(r.a, h, "LeftHandIndex1"), "mixamorig:LeftHandIndex1");
  EXPECT_EQ(node_of(r.a, h, "LeftHandIndex3"), "mixamorig:LeftHandIndex3");  // 4 is the fingertip
  EXPECT_EQ(node_of(r.a, h, "LeftHandIndex0"), "(none)");
  EXPECT_EQ(node_of(r.a, h, "RightToeBase"), "mixamorig:RightToeBase");
  // Every mapped node is a different one.
  std::vector<int> nodes;
  for (const auto& b : h.bones) nodes.push_back(b.node);
  std::sort(nodes.begin(), nodes.end());
  EXPECT_EQ(std::adjacent_find(nodes.begin(), nodes.end()), nodes.end());
  EXPECT_EQ(h.bones.size(), canonical_bones().size() - 10);  // no metacarpals, no eyes
}

TEST(Humanoid, GameEngineNamesTwistBonesAndTwoSpineBones) {
  RigBuilder r;
  r.add("root").add("pelvis", "root").chain("pelvis", {"spine_01", "spine_02", "neck_01", "head"});
  for (const std::string s : {"l", "r"}) {
    r.chain("spine_02", {"clavicle_" + s, "upperarm_" + s, "lowerarm_" + s, "hand_" + s});
    r.add("upperarm_twist_01_" + s, "upperarm_" + s);
    for (const std::string f : {"thumb", "index", "middle", "ring", "pinky"}) {
      if (f != "thumb") r.add(f + "_metacarpal_" + s, "hand_" + s);
      const std::string base = f == "thumb" ? "hand_" + s : f + "_metacarpal_" + s;
      r.chain(base, {f + "_01_" + s, f + "_02_" + s, f + "_03_" + s});
    }
    r.chain("pelvis", {"thigh_" + s, "calf_" + s, "foot_" + s, "ball_" + s});
  }
  const HumanoidMap h = find_humanoid(r.a);
  EXPECT_EQ(node_of(r.a, h, "Hips"), "pelvis");
  EXPECT_EQ(node_of(r.a, h, "Spine"), "spine_01");
  EXPECT_EQ(node_of(r.a, h, "Spine1"), "(none)");
  EXPECT_EQ(node_of(r.a, h, "Spine2"), "spine_02");  // the bone the shoulders hang from
  EXPECT_EQ(node_of(r.a, h, "Neck"), "neck_01");
  EXPECT_EQ(node_of(r.a, h, "LeftShoulder"), "clavicle_l");
  EXPECT_EQ(node_of(r.a, h, "LeftArm"), "upperarm_l");  // not the twist bone
  EXPECT_EQ(node_of(r.a, h, "RightForeArm"), "lowerarm_r");
  EXPECT_EQ(node_of(r.a, h, "RightHandIndex0"), "index_metacarpal_r");
  EXPECT_EQ(node_of(r.a, h, "RightHandIndex1"), "index_01_r");
  EXPECT_EQ(node_of(r.a, h, "LeftHandThumb1"), "thumb_01_l");
  EXPECT_EQ(node_of(r.a, h, "LeftUpLeg"), "thigh_l");
  EXPECT_EQ(node_of(r.a, h, "LeftLeg"), "calf_l");
  EXPECT_EQ(node_of(r.a, h, "LeftToeBase"), "ball_l");
}

TEST(Humanoid, BlenderSideSuffixesAndUnnamedSpine) {
  RigBuilder r;
  r.add("Armature").add("hips", "Armature").chain("hips", {"torso", "chest", "upper_chest", "neck", "head"});
  for (const std::string s : {"L", "R"}) {
    r.chain("upper_chest", {"shoulder." + s, "upper_arm." + s, "forearm." + s, "hand." + s});
    r.chain("hand." + s, {"thumb.01." + s, "thumb.02." + s, "thumb.03." + s});
    r.chain("hand." + s, {"f_index.01." + s, "f_index.02." + s, "f_index.03." + s});
    r.chain("hips", {"thigh." + s, "shin." + s, "foot." + s, "toe." + s});
  }
  const HumanoidMap h = find_humanoid(r.a);
  EXPECT_TRUE(h.has_signing_core());
  EXPECT_EQ(node_of(r.a, h, "Spine"), "torso");
  EXPECT_EQ(node_of(r.a, h, "Spine1"), "chest");
  EXPECT_EQ(node_of(r.a, h, "Spine2"), "upper_chest");
  EXPECT_EQ(node_of(r.a, h, "LeftArm"), "upper_arm.L");
  EXPECT_EQ(node_of(r.a, h, "RightHand"), "hand.R");
  EXPECT_EQ(node_of(r.a, h, "RightHandThumb3"), "thumb.03.R");
  EXPECT_EQ(node_of(r.a, h, "LeftHandIndex2"), "f_index.02.L");
  EXPECT_EQ(node_of(r.a, h, "LeftLeg"), "shin.L");
}

TEST(Humanoid, NoHumanoidIsAClearError) {
  RigBuilder r;
  r.add("Root").chain("Root", {"Bone", "Bone.001", "Bone.002"});
  const HumanoidMap h = find_humanoid(r.a);
  EXPECT_FALSE(h.has_signing_core());
  const Skeleton sk = synth::make_signer_skeleton();
  r.a.source = "bones.glb";
  auto map = RigMap::guess(sk, r.a);
  ASSERT_FALSE(map);
  EXPECT_EQ(map.error().code, ErrorCode::not_found);
  EXPECT_NE(map.error().to_string().find("LeftArm"), std::string::npos) << map.error().to_string();
}

TEST(Humanoid, VrmZeroBonesFoldTheChestAndRenameTheThumb) {
  auto g = load_avatar(kGodette);
  ASSERT_TRUE(g) << g.error().to_string();
  EXPECT_EQ(g->format, AvatarFormat::vrm0);
  EXPECT_EQ(g->humanoid.size(), 45u);
  const HumanoidMap h = find_humanoid(*g);
  EXPECT_EQ(h.convention, HumanoidMap::Convention::vrm);
  EXPECT_EQ(node_of(*g, h, "Hips"), "pelvis_Armature");
  EXPECT_EQ(node_of(*g, h, "Spine"), "tummy_Armature");
  EXPECT_EQ(node_of(*g, h, "Spine2"), "chest_Armature");  // no upperChest: chest carries the shoulders
  EXPECT_EQ(node_of(*g, h, "LeftHandThumb1"), "thumb.1.l_Armature");  // VRM 0.x thumbProximal
  EXPECT_EQ(node_of(*g, h, "LeftHandIndex1"), "Finger.l_Armature");
  EXPECT_EQ(node_of(*g, h, "RightHandPinky3"), "f3c.r_Armature");
  EXPECT_NE(std::find(h.missing.begin(), h.missing.end(), "LeftHandRing1"),
            h.missing.end());  // three fingers
}

// A VRM 1.0 file: Khronos' SimpleMorph (one mesh, two targets) with a humanoid node tree and
// VRMC_vrm's bones (an object keyed by bone) and expressions (binds by node, weights 0..1).
TEST(Humanoid, VrmOneBonesAndExpressions) {
  std::ifstream in(kData + "/gltf/SimpleMorph.gltf");
  nlohmann::json doc = nlohmann::json::parse(in);
  auto node = [&](const std::string& name, std::vector<int> children) {
    doc["nodes"].push_back({{"name", name}, {"children", children}, {"translation", {0.0, 0.1, 0.0}}});
    return static_cast<int>(doc["nodes"].size() - 1);
  };
  // Children first so that indices are known: thumb, hand, arm chains, then the trunk.
  const int lthumb2 = node("lt2", {});
  const int lthumb1 = node("lt1", {lthumb2});
  const int lthumb0 = node("lt0", {lthumb1});
  const int lhand = node("lh", {lthumb0});
  const int llow = node("lla", {lhand});
  const int lup = node("lua", {llow});
  const int rhand = node("rh", {});
  const int rlow = node("rla", {rhand});
  const int rup = node("rua", {rlow});
  const int head = node("hd", {});
  const int neck = node("nk", {head});
  const int chest = node("ch", {neck, lup, rup});
  const int spine = node("sp", {chest});
  const int hips = node("hp", {spine});
  doc["scenes"][0]["nodes"].push_back(hips);
  doc["extensionsUsed"] = {"VRMC_vrm"};
  nlohmann::json bones;
  const std::vector<std::pair<std::string, int>> bone_nodes = {{"hips", hips},
                                                               {"spine", spine},
                                                               {"chest", chest},
                                                               {"neck", neck},
                                                               {"head", head},
                                                               {"leftUpperArm", lup},
                                                               {"leftLowerArm", llow},
                                                               {"leftHand", lhand},
                                                               {"rightUpperArm", rup},
                                                               {"rightLowerArm", rlow},
                                                               {"rightHand", rhand},
                                                               {"leftThumbMetacarpal", lthumb0},
                                                               {"leftThumbProximal", lthumb1},
                                                               {"leftThumbDistal", lthumb2}};
  for (const auto& [b, n] : bone_nodes) bones[b] = {{"node", n}};
  nlohmann::json bind;
  bind["node"] = 0;
  bind["index"] = 1;
  bind["weight"] = 0.8;
  nlohmann::json& vrm = doc["extensions"]["VRMC_vrm"];
  vrm["specVersion"] = "1.0";
  vrm["humanoid"]["humanBones"] = bones;
  vrm["expressions"]["preset"]["aa"]["morphTargetBinds"] = nlohmann::json::array({bind});
  const std::string text = doc.dump();
  auto a = load_avatar_from_memory(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                                   "vrm1.gltf");
  ASSERT_TRUE(a) << a.error().to_string();
  EXPECT_EQ(a->format, AvatarFormat::vrm1);
  EXPECT_EQ(a->humanoid.size(), bone_nodes.size());
  const HumanoidMap h = find_humanoid(*a);
  EXPECT_EQ(h.convention, HumanoidMap::Convention::vrm);
  EXPECT_TRUE(h.has_signing_core());
  EXPECT_EQ(node_of(*a, h, "LeftHandThumb1"), "lt0");  // 1.0's metacarpal
  EXPECT_EQ(node_of(*a, h, "LeftHandThumb2"), "lt1");
  EXPECT_EQ(node_of(*a, h, "Spine2"), "ch");
  ASSERT_EQ(a->expressions.size(), 1u);
  EXPECT_EQ(a->expressions[0].name, "aa");
  ASSERT_EQ(a->expressions[0].binds.size(), 1u);
  EXPECT_EQ(a->expressions[0].binds[0].mesh, 0);
  EXPECT_EQ(a->expressions[0].binds[0].target, 1);
  EXPECT_FLOAT_EQ(a->expressions[0].binds[0].weight, 0.8f);
  // aa from the open jaw, through the bind's weight.
  const std::vector<std::string> names = {"jawOpen", "mouthFunnel"};
  const FaceBinding b = FaceBinding::create(*a, names);
  EXPECT_EQ(b.scheme(), FaceBinding::Scheme::vrm);
  AvatarPose pose = AvatarPose::rest(*a);
  b.apply(std::vector<float>{0.5f, 0.0f}, pose);
  EXPECT_FLOAT_EQ(pose.weights[0][1], 0.4f);
  // A bind to a target that does not exist is an error naming the expression.
  doc["extensions"]["VRMC_vrm"]["expressions"]["preset"]["aa"]["morphTargetBinds"][0]["index"] = 7;
  const std::string bad = doc.dump();
  auto e = load_avatar_from_memory(std::span(reinterpret_cast<const std::uint8_t*>(bad.data()), bad.size()),
                                   "vrm1.gltf");
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::out_of_bounds);
  EXPECT_NE(e.error().to_string().find("'aa'"), std::string::npos) << e.error().to_string();
}

TEST(Humanoid, FacingIsFoundFromTheSkeleton) {
  struct Case {
    std::string file;
    float z;
  };
  for (const Case& c : {Case{kSigner, 1.0f}, Case{kValid, 1.0f}, Case{kGodette, -1.0f}, Case{kRobot, 1.0f}}) {
    auto a = load_avatar(c.file);
    ASSERT_TRUE(a) << a.error().to_string();
    AvatarPose rest = AvatarPose::rest(*a);
    std::vector<glm::mat4> world(a->nodes.size());
    world_matrices(*a, rest, world);
    std::vector<glm::vec3> pos(world.size());
    for (std::size_t i = 0; i < world.size(); ++i) pos[i] = glm::vec3(world[i][3]);
    const BodyFrame f = body_frame(find_humanoid(*a), pos);
    EXPECT_TRUE(f.from_skeleton) << c.file;
    EXPECT_NEAR(f.forward.z, c.z, 0.02f) << c.file;
    EXPECT_NEAR(f.forward.y, 0.0f, 1e-6f) << c.file;
    EXPECT_GT(f.head.y, f.hips.y) << c.file;
  }
}

// World positions of the avatar's nodes after retargeting `rotations` (corpus local rotations).
std::vector<glm::vec3> retargeted(const Avatar& a, Retargeter& r, const Skeleton& sk,
                                  std::span<const glm::quat> rotations) {
  AvatarPose pose = AvatarPose::rest(a);
  r.apply(rotations, sk.offsets, pose);
  std::vector<glm::mat4> world(a.nodes.size());
  world_matrices(a, pose, world);
  std::vector<glm::vec3> pos(world.size());
  for (std::size_t i = 0; i < world.size(); ++i) pos[i] = glm::vec3(world[i][3]);
  return pos;
}

TEST(Humanoid, AnAvatarFacingBackwardsSignsWithItsOwnHands) {
  auto g = load_avatar(kGodette);
  ASSERT_TRUE(g) << g.error().to_string();
  const Skeleton sk = synth::make_signer_skeleton();
  auto map = RigMap::guess(sk, *g);
  ASSERT_TRUE(map) << map.error().to_string();
  // The corpus raises its left forearm forward (+Z, the corpus's front): the avatar's left hand
  // must go to the avatar's front (-Z) and stay on its own left (-X).
  std::vector<glm::quat> rot(sk.joint_count(), glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  rot[static_cast<std::size_t>(sk.find("LeftArm"))] =
      glm::angleAxis(glm::radians(-90.0f), glm::vec3(0, 1, 0));
  const int lhand = g->find_node("hand.l_Armature");
  const int lshoulder = g->find_node("upper_arm.l_Armature");
  auto aligned = Retargeter::create(sk, *g, *map);
  ASSERT_TRUE(aligned);
  EXPECT_NEAR(aligned->report().facing_turn_deg, 180.0f, 0.5f);
  const auto pa = retargeted(*g, *aligned, sk, rot);
  const glm::vec3 reach = pa[static_cast<std::size_t>(lhand)] - pa[static_cast<std::size_t>(lshoulder)];
  EXPECT_LT(reach.z, -0.25f);  // in front of Godette
  EXPECT_NEAR(reach.x, 0.0f, 0.05f);
  // Without the facing turn, the same rotation sends the hand behind the back.
  RetargetOptions off;
  off.align_facing = false;
  auto unaligned = Retargeter::create(sk, *g, *map, off);
  ASSERT_TRUE(unaligned);
  const auto pu = retargeted(*g, *unaligned, sk, rot);
  EXPECT_GT((pu[static_cast<std::size_t>(lhand)] - pu[static_cast<std::size_t>(lshoulder)]).z, 0.0f);
}

TEST(Humanoid, TheTrunkKeepsItsRestOrientation) {
  // RobotExpressive's legs hang from a joint above its hips joint and its torso mesh from the
  // hips: aligning "bone directions" there would tip the torso over. Under the corpus's bind pose
  // every trunk node keeps its rest world transform, and so does the torso mesh hung from it.
  auto a = load_avatar(kRobot);
  ASSERT_TRUE(a) << a.error().to_string();
  const Skeleton sk = synth::make_signer_skeleton();
  auto map = RigMap::guess(sk, *a);
  ASSERT_TRUE(map) << map.error().to_string();
  auto r = Retargeter::create(sk, *a, *map);
  ASSERT_TRUE(r);
  AvatarPose pose = AvatarPose::rest(*a);
  std::vector<glm::mat4> rest(a->nodes.size());
  std::vector<glm::mat4> bind(a->nodes.size());
  world_matrices(*a, pose, rest);
  const std::vector<glm::quat> identity(sk.joint_count(), glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  r->apply(identity, sk.offsets, pose);
  world_matrices(*a, pose, bind);
  for (std::size_t i = 0; i < a->nodes.size(); ++i) {
    const std::string& n = a->nodes[i].name;
    if (n != "Body" && n != "Torso" && n != "Abdomen" && n != "Neck") continue;
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(bind[i][c][k], rest[i][c][k], 1e-3f) << n << " [" << c << "][" << k << "]";
  }
}

TEST(FaceBinding, RocketboxRulesCombineVisemesAndMoveTheTeeth) {
  auto a = load_avatar(kValid);
  ASSERT_TRUE(a) << a.error().to_string();
  const std::vector<std::string> names = arkit_names();
  const FaceBinding b = FaceBinding::create(*a, names);
  EXPECT_EQ(b.scheme(), FaceBinding::Scheme::rocketbox);
  auto in = [&](std::string_view n) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  auto weight = [&](const AvatarPose& pose, std::string_view target) {
    for (std::size_t m = 0; m < a->meshes.size(); ++m)
      for (std::size_t t = 0; t < a->meshes[m].target_count(); ++t)
        if (a->meshes[m].target_names[t] == target) return pose.weights[m][t];
    ADD_FAILURE() << "no target " << target;
    return -1.0f;
  };
  std::vector<float> w(names.size(), 0.0f);
  w[in("jawOpen")] = 0.8f;
  w[in("mouthFunnel")] = 0.5f;
  w[in("eyeBlinkLeft")] = 1.0f;
  w[in("cheekPuff")] = 0.3f;
  AvatarPose pose = AvatarPose::rest(*a);
  b.apply(w, pose);
  EXPECT_FLOAT_EQ(weight(pose, "h_expressions.MouthOpen_h"), 0.8f * 0.5f);
  EXPECT_FLOAT_EQ(weight(pose, "h_expressions.AO_a_h"), 0.5f);
  EXPECT_NEAR(weight(pose, "h_expressions.UW_U_h"), 0.5f * 0.2f, 1e-6f);
  EXPECT_FLOAT_EQ(weight(pose, "h_teeth.t_MouthOpen_h"), 0.8f * 0.5f);  // the teeth follow the jaw
  EXPECT_FLOAT_EQ(weight(pose, "h_expressions.LeyeClose_h"), 1.0f);
  EXPECT_FLOAT_EQ(weight(pose, "h_expressions.ReyeClose_h"), 0.0f);
  EXPECT_FLOAT_EQ(weight(pose, "h_expressions.Lblow_h"), 0.3f);
  EXPECT_FLOAT_EQ(weight(pose, "h_expressions.Rblow_h"), 0.3f);
  // A second frame replaces the first (driven targets are reset, not accumulated).
  std::fill(w.begin(), w.end(), 0.0f);
  b.apply(w, pose);
  EXPECT_FLOAT_EQ(weight(pose, "h_expressions.AO_a_h"), 0.0f);
  EXPECT_FALSE(b.describe(*a, names).empty());
}

TEST(FaceBinding, VrmExpressionsSplitTheBlinkAndClamp) {
  auto g = load_avatar(kGodette);
  ASSERT_TRUE(g) << g.error().to_string();
  ASSERT_FALSE(g->expressions.empty());
  EXPECT_EQ(g->meshes[0].target_names[3], "blink_left");  // primitive extras.targetNames
  const std::vector<std::string> names = arkit_names();
  const FaceBinding b = FaceBinding::create(*g, names);
  EXPECT_EQ(b.scheme(), FaceBinding::Scheme::vrm);
  auto in = [&](std::string_view n) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  std::vector<float> w(names.size(), 0.0f);
  w[in("eyeBlinkLeft")] = 1.0f;
  w[in("eyeBlinkRight")] = 0.6f;
  w[in("jawOpen")] = 1.0f;
  w[in("browDownLeft")] = 1.0f;
  w[in("browDownRight")] = 1.0f;
  AvatarPose pose = AvatarPose::rest(*g);
  b.apply(w, pose);
  // Blink (targets 3 and 4) at 0.6 plus Blink_L at 0.4 on the left eye; Angry adds 0.25 to both
  // eyes; the sum is clamped to 1.
  EXPECT_FLOAT_EQ(pose.weights[0][3], 1.0f);
  EXPECT_FLOAT_EQ(pose.weights[0][4], 0.6f + 0.25f);
  // A (target 5) from the open jaw, plus Angry's 0.25: clamped.
  EXPECT_FLOAT_EQ(pose.weights[0][5], 1.0f);
  EXPECT_FLOAT_EQ(pose.weights[0][14], 1.0f);  // Angry's brows
}

TEST(FaceBinding, AFaceWithoutTargetsGetsNone) {
  auto a = load_avatar(kData + "/gltf/SimpleSkin.gltf");
  ASSERT_TRUE(a) << a.error().to_string();
  const std::vector<std::string> names = arkit_names();
  const FaceBinding b = FaceBinding::create(*a, names);
  EXPECT_EQ(b.scheme(), FaceBinding::Scheme::none);
  EXPECT_EQ(b.missing().size(), names.size());
  AvatarPose pose = AvatarPose::rest(*a);
  b.apply(std::vector<float>(names.size(), 1.0f), pose);  // nothing to write, nothing breaks
}

TEST(Describe, NamesTheConventionTheMissingBonesTheFacingAndTheFace) {
  auto g = load_avatar(kGodette);
  ASSERT_TRUE(g) << g.error().to_string();
  const Skeleton sk = synth::make_signer_skeleton();
  const std::vector<std::string> names = arkit_names();
  const std::string text = describe_avatar(*g, &sk, names);
  for (const char* want :
       {"format: VRM 0.x", "bones (by VRM humanoid): 45 of 62", "LeftHand = hand.l_Armature",
        "missing: Spine1 LeftEye RightEye", "LeftHandRing1", "facing: (0.00, 0.00, -1.00)",
        "facing turned by 180 deg", "face (by VRM expressions)",
        "min(eyeBlinkLeft, eyeBlinkRight) -> blink_left, blink_right"})
    EXPECT_NE(text.find(want), std::string::npos) << want << "\n" << text;
}

// Where the hands go while signing, on the generated signer and on a real avatar: wrist and
// fingertip positions relative to the shoulders' midpoint, in shoulder widths, over a corpus take.
TEST(Humanoid, HandsReachTheSamePlacesOnTheRealAvatar) {
  auto take = import::read_bvh_file(kData + "/corpus/take01.bvh");
  ASSERT_TRUE(take) << take.error().to_string();
  const Skeleton& sk = take->motion.skeleton;
  auto signer = load_avatar(kSigner);
  auto valid = load_avatar(kValid);
  ASSERT_TRUE(signer && valid);
  struct Rig {
    const Avatar* a;
    std::optional<Retargeter> r;
    HumanoidMap h;
  };
  std::vector<Rig> rigs;
  for (const Avatar* a : {&*signer, &*valid}) {
    auto map = RigMap::guess(sk, *a);
    ASSERT_TRUE(map) << map.error().to_string();
    auto r = Retargeter::create(sk, *a, *map);
    ASSERT_TRUE(r);
    rigs.push_back({a, std::move(*r), find_humanoid(*a)});
  }
  double sum = 0.0;
  double worst = 0.0;
  std::size_t count = 0;
  const std::size_t frames = take->motion.frame_count;
  for (std::size_t f = 0; f < frames; f += 10) {
    const auto rot = take->motion.frame_rotations(static_cast<std::uint32_t>(f));
    std::array<std::array<glm::vec3, 4>, 2> where{};
    for (std::size_t k = 0; k < 2; ++k) {
      Rig& rig = rigs[k];
      AvatarPose pose = AvatarPose::rest(*rig.a);
      rig.r->apply(rot, take->motion.frame_translations(static_cast<std::uint32_t>(f)), pose);
      std::vector<glm::mat4> world(rig.a->nodes.size());
      world_matrices(*rig.a, pose, world);
      auto at = [&](std::string_view b) {
        return glm::vec3(world[static_cast<std::size_t>(rig.h.node(b))][3]);
      };
      const glm::vec3 mid = 0.5f * (at("LeftArm") + at("RightArm"));
      const float width = glm::length(at("LeftArm") - at("RightArm"));
      // Both bodies face the same way (same corpus motion, both face +Z at rest).
      const char* bones[4] = {"LeftHand", "RightHand", "LeftHandIndex3", "RightHandIndex3"};
      for (int b = 0; b < 4; ++b) where[k][static_cast<std::size_t>(b)] = (at(bones[b]) - mid) / width;
    }
    for (std::size_t b = 0; b < 4; ++b) {
      const double d = glm::length(where[0][b] - where[1][b]);
      sum += d;
      worst = std::max(worst, d);
      ++count;
    }
  }
  const double mean = sum / static_cast<double>(count);
  std::printf(
      "hands, VALID against the generated signer: mean %.3f, max %.3f shoulder widths over %zu points\n",
      mean, worst, count);
  EXPECT_LT(mean, 0.35);
}

}  // namespace
}  // namespace signcom::render
