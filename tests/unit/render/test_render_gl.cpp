// Golden images of the GLES renderer on the headless display (Mesa llvmpipe), compared with
// committed reference PNGs (tests/golden/) by PSNR. SIGNCOM_UPDATE_GOLDEN=1 rewrites the references.
// Skips when no headless EGL display can be opened.

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>

#include <signcom/gltf/tiny_gltf.h>  // tinygltf under the project's private namespace (signcom::gltf)
#include "alloc_counter.h"
#include "signcom/platform/display.h"
#include "signcom/render/avatar.h"
#include "signcom/render/face_binding.h"
#include "signcom/render/image.h"
#include "signcom/render/pose.h"
#include "signcom/render/renderer.h"
#include "signcom/render/retarget.h"
#include "signcom/synth/skeleton.h"
#include "tolerances.h"

namespace signcom::render {
namespace {

// SIGNCOM_SIGNER_GLB overrides the bundled avatar (to regenerate references from a given version).
const std::string kSigner = std::getenv("SIGNCOM_SIGNER_GLB") != nullptr
                                ? std::string(std::getenv("SIGNCOM_SIGNER_GLB"))
                                : std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatar/signer.glb";
const std::string kRobot = std::string(SIGNCOM_TEST_DATA) + "/gltf/RobotExpressive.glb";
constexpr int kW = 320;
constexpr int kH = 240;

class RenderGolden : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
    platform::DisplayOptions o;
    o.width = kW;
    o.height = kH;
    auto d = platform::open_display(platform::DisplayKind::headless, o);
    if (!d) GTEST_SKIP() << "no headless EGL display: " << d.error().to_string();
    display_ = std::move(*d);
  }

  Image render(const Avatar& a, const AvatarPose& pose, const RenderOptions& options,
               FrameStats* stats = nullptr) {
    auto r = Renderer::create(a, kW, kH, options);
    EXPECT_TRUE(r) << r.error().to_string();
    Image img;
    if (!r) return img;
    r->draw(pose, display_->framebuffer());
    r->read_back(display_->framebuffer(), img);
    if (stats != nullptr) *stats = r->last_frame();
    return img;
  }

  void expect_golden(const Image& img, const std::string& name) {
    const std::filesystem::path ref =
        std::filesystem::path(SIGNCOM_SOURCE_DIR) / "tests/golden" / (name + ".png");
    const std::filesystem::path got = std::filesystem::path(SIGNCOM_BINARY_DIR) / ("golden_" + name + ".png");
    ASSERT_TRUE(write_png(got, img));
    if (const char* u = std::getenv("SIGNCOM_UPDATE_GOLDEN"); u != nullptr && std::string(u) == "1") {
      ASSERT_TRUE(write_png(ref, img));
    }
    auto expected = read_png(ref);
    ASSERT_TRUE(expected) << expected.error().to_string()
                          << " (run with SIGNCOM_UPDATE_GOLDEN=1 to create it)";
    auto p = psnr(img, *expected);
    ASSERT_TRUE(p);
    EXPECT_GE(*p, test::kGoldenPsnrDb) << name << ": render in " << got;
  }

  std::unique_ptr<platform::Display> display_;
};

TEST_F(RenderGolden, SignerBindPose) {
  auto a = load_avatar(kSigner);
  ASSERT_TRUE(a);
  const Image img = render(*a, AvatarPose::rest(*a), RenderOptions{});
  expect_golden(img, "signer_bind");
  // Sanity on the picture itself: the background corner, the shirt in the middle.
  EXPECT_NEAR(img.rgba[0], 204, 2);
  const std::size_t mid = (static_cast<std::size_t>(kH) * 2 / 3 * kW + kW / 2) * 4;
  EXPECT_LT(img.rgba[mid], 100);
}

// A handshape (index pointing, other fingers curled, thumb across) through the retargeter, framed
// on the right hand.
TEST_F(RenderGolden, SignerHandshapeCloseUp) {
  const Skeleton corpus = synth::make_signer_skeleton();
  auto a = load_avatar(kSigner);
  ASSERT_TRUE(a);
  auto r = Retargeter::create(corpus, *a, RigMap::same_names(corpus));
  ASSERT_TRUE(r);
  std::vector<glm::quat> rot(corpus.joint_count(), glm::quat(1, 0, 0, 0));
  for (const char* f : {"Middle", "Ring", "Pinky"}) {
    for (int k = 1; k <= 3; ++k) {
      rot[static_cast<std::size_t>(corpus.find(std::string("RightHand") + f + std::to_string(k)))] =
          glm::angleAxis(glm::radians(k == 1 ? 80.0f : 70.0f), glm::vec3(0, 0, 1));
    }
  }
  rot[static_cast<std::size_t>(corpus.find("RightHandThumb1"))] =
      glm::angleAxis(glm::radians(35.0f), glm::vec3(0, 1, 0));
  rot[static_cast<std::size_t>(corpus.find("RightHandThumb2"))] =
      glm::angleAxis(glm::radians(40.0f), glm::vec3(0, 0, 1));
  rot[static_cast<std::size_t>(corpus.find("RightHand"))] =
      glm::angleAxis(glm::radians(-60.0f), glm::vec3(1, 0, 0));
  AvatarPose pose = AvatarPose::rest(*a);
  r->apply(rot, corpus.offsets, pose);
  RenderOptions o;
  o.camera.framing = CameraOptions::Framing::node;
  o.camera.node = "RightHand";
  o.camera.node_half_height = 0.12f;
  expect_golden(render(*a, pose, o), "signer_handshape");
}

TEST_F(RenderGolden, SignerFaceWithStrongMorphWeights) {
  auto a = load_avatar(kSigner);
  ASSERT_TRUE(a);
  AvatarPose pose = AvatarPose::rest(*a);
  const Mesh& head = a->meshes[1];
  int set = 0;
  for (std::size_t t = 0; t < head.target_count(); ++t) {
    const std::string& n = head.target_names[t];
    if (n == "jawOpen" || n == "browInnerUp" || n == "eyeBlinkLeft" || n == "mouthSmileLeft" ||
        n == "mouthSmileRight" || n == "cheekPuff" || n == "noseSneerRight") {
      pose.weights[1][t] = n == "jawOpen" ? 0.7f : 1.0f;
      ++set;
    }
  }
  ASSERT_EQ(set, 7);
  RenderOptions o;
  o.camera.framing = CameraOptions::Framing::face;
  FrameStats stats;
  const Image img = render(*a, pose, o, &stats);
  expect_golden(img, "signer_face_morphs");
  // Only the active weights cost: 7 targets on each of the head's 3 primitives.
  EXPECT_EQ(stats.active_morph_targets, 21u);
  // The neutral face differs from it.
  const Image neutral = render(*a, AvatarPose::rest(*a), o);
  EXPECT_LT(*psnr(img, neutral), 30.0);
}

// RobotExpressive's own "Wave" at 1.25 s; its joint matrices are checked against pygltflib + numpy
// by the ctest RenderWaveJointsMatchPygltflib.
TEST_F(RenderGolden, RobotExpressiveWave) {
  auto a = load_avatar(kRobot);
  ASSERT_TRUE(a);
  AvatarPose pose = AvatarPose::rest(*a);
  sample_animation(*a, a->find_animation("Wave"), 1.25f, pose);
  RenderOptions o;
  o.camera.framing = CameraOptions::Framing::full_body;
  expect_golden(render(*a, pose, o), "robot_wave");
}

// The real avatars (docs/avatar.md): a VALID avatar (meshopt, quantised, WebP, a normal map)
// signing through the retargeter with its Rocketbox face driven by ARKit weights, and Godette (a
// VRM 0.x avatar that faces -Z) seen from the front by the default framing.
const std::string kValid = std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatars/VALID_White_F_1_Casual.glb";
const std::string kGodette = std::string(SIGNCOM_TEST_DATA) + "/gltf/Godette_vrm_v4.vrm";

// Both forearms raised in front of the chest, the right hand's index pointing.
std::vector<glm::quat> signing_pose(const Skeleton& corpus) {
  std::vector<glm::quat> rot(corpus.joint_count(), glm::quat(1, 0, 0, 0));
  auto set = [&](const char* n, glm::quat q) { rot[static_cast<std::size_t>(corpus.find(n))] = q; };
  set("LeftArm", glm::angleAxis(glm::radians(-70.0f), glm::vec3(0, 0, 1)) *
                     glm::angleAxis(glm::radians(-30.0f), glm::vec3(0, 1, 0)));
  set("RightArm", glm::angleAxis(glm::radians(70.0f), glm::vec3(0, 0, 1)) *
                      glm::angleAxis(glm::radians(30.0f), glm::vec3(0, 1, 0)));
  set("LeftForeArm", glm::angleAxis(glm::radians(-100.0f), glm::vec3(0, 1, 0)));
  set("RightForeArm", glm::angleAxis(glm::radians(100.0f), glm::vec3(0, 1, 0)));
  for (const char* f : {"Middle", "Ring", "Pinky"})
    for (int k = 1; k <= 3; ++k)
      rot[static_cast<std::size_t>(corpus.find(std::string("RightHand") + f + std::to_string(k)))] =
          glm::angleAxis(glm::radians(75.0f), glm::vec3(0, 0, 1));
  return rot;
}

TEST_F(RenderGolden, ValidAvatarSignsWithItsFace) {
  const Skeleton corpus = synth::make_signer_skeleton();
  auto a = load_avatar(kValid);
  ASSERT_TRUE(a) << a.error().to_string();
  auto map = RigMap::guess(corpus, *a);
  ASSERT_TRUE(map) << map.error().to_string();
  auto r = Retargeter::create(corpus, *a, *map);
  ASSERT_TRUE(r);
  AvatarPose pose = AvatarPose::rest(*a);
  r->apply(signing_pose(corpus), corpus.offsets, pose);
  const Image neutral = render(*a, pose, RenderOptions{});
  std::vector<std::string> names = {"jawOpen",     "eyeBlinkLeft",   "eyeBlinkRight",
                                    "browInnerUp", "mouthSmileLeft", "mouthSmileRight"};
  const FaceBinding face = FaceBinding::create(*a, names);
  ASSERT_EQ(face.scheme(), FaceBinding::Scheme::rocketbox);
  face.apply(std::vector<float>{0.6f, 1.0f, 1.0f, 0.8f, 0.7f, 0.7f}, pose);
  FrameStats stats;
  const Image expressive = render(*a, pose, RenderOptions{}, &stats);
  EXPECT_GT(stats.active_morph_targets, 5u);
  expect_golden(expressive, "valid_signing");
  // The face moved and little else did: the upper fifth of the picture (the head) changed more
  // than the lower half (hands and body).
  auto diff = [&](int y0, int y1) {
    double sum = 0.0;
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < kW; ++x)
        for (int c = 0; c < 3; ++c) {
          const std::size_t i = (static_cast<std::size_t>(y) * kW + static_cast<std::size_t>(x)) * 4 +
                                static_cast<std::size_t>(c);
          sum += std::abs(static_cast<int>(expressive.rgba[i]) - static_cast<int>(neutral.rgba[i]));
        }
    return sum / (static_cast<double>(y1 - y0) * kW * 3);
  };
  EXPECT_GT(diff(0, kH / 5), 4.0 * diff(kH / 2, kH));
  EXPECT_GT(diff(0, kH / 5), 0.1);  // 0.18 measured: the head is a small part of the band
}

TEST_F(RenderGolden, GodetteIsSeenFromTheFront) {
  auto a = load_avatar(kGodette);
  ASSERT_TRUE(a) << a.error().to_string();
  const Image front = render(*a, AvatarPose::rest(*a), RenderOptions{});
  expect_golden(front, "godette_front");
  // Her green eyes are in the picture (from behind, only blue hair would be).
  std::size_t green = 0;
  for (std::size_t i = 0; i < front.rgba.size(); i += 4)
    if (front.rgba[i + 1] > front.rgba[i] + 40 && front.rgba[i + 1] > front.rgba[i + 2] + 10) ++green;
  EXPECT_GT(green, 20u);
  RenderOptions back;
  back.camera.yaw_deg = 180.0f;
  const Image behind = render(*a, AvatarPose::rest(*a), back);
  std::size_t green_behind = 0;
  for (std::size_t i = 0; i < behind.rgba.size(); i += 4)
    if (behind.rgba[i + 1] > behind.rgba[i] + 40 && behind.rgba[i + 1] > behind.rgba[i + 2] + 10)
      ++green_behind;
  EXPECT_LT(green_behind * 4, green);
}

// A synthetic glTF with a 300-joint skin (a chain of quads, one joint each) and one mesh with 80
// morph targets: loads, draws, and only the active target costs.
std::vector<std::uint8_t> big_rig_glb(int joints, int targets) {
  namespace tg = tinygltf;
  tg::Model m;
  std::vector<float> pos, wts, ibm, deltas;
  std::vector<std::uint16_t> jts;
  std::vector<std::uint32_t> idx;
  for (int j = 0; j < joints; ++j) {
    const float y = 0.01f * static_cast<float>(j);
    for (int k = 0; k < 4; ++k) {
      pos.insert(pos.end(), {k % 2 == 0 ? -0.05f : 0.05f, y + (k < 2 ? 0.0f : 0.009f), 0.0f});
      jts.insert(jts.end(), {static_cast<std::uint16_t>(j), 0, 0, 0});
      wts.insert(wts.end(), {1.0f, 0.0f, 0.0f, 0.0f});
    }
    const std::uint32_t b = static_cast<std::uint32_t>(j) * 4;
    idx.insert(idx.end(), {b, b + 1, b + 2, b + 1, b + 3, b + 2});
    const float inv[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -y, 0, 1};
    ibm.insert(ibm.end(), inv, inv + 16);
  }
  const std::size_t nv = pos.size() / 3;
  for (int t = 0; t < targets; ++t)
    for (std::size_t v = 0; v < nv; ++v) deltas.insert(deltas.end(), {t == 70 ? 0.05f : 0.0f, 0.0f, 0.0f});
  tg::Buffer buffer;
  auto add_view = [&](const void* data, std::size_t bytes) {
    while (buffer.data.size() % 4 != 0) buffer.data.push_back(0);
    tg::BufferView v;
    v.buffer = 0;
    v.byteOffset = buffer.data.size();
    v.byteLength = bytes;
    const auto* p = static_cast<const unsigned char*>(data);
    buffer.data.insert(buffer.data.end(), p, p + bytes);
    m.bufferViews.push_back(v);
    return static_cast<int>(m.bufferViews.size() - 1);
  };
  auto add_accessor = [&](int view, int ctype, int type, std::size_t count, std::size_t offset = 0) {
    tg::Accessor a;
    a.bufferView = view;
    a.byteOffset = offset;
    a.componentType = ctype;
    a.type = type;
    a.count = count;
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size() - 1);
  };
  tg::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  const int pa = add_accessor(add_view(pos.data(), pos.size() * 4), TINYGLTF_COMPONENT_TYPE_FLOAT,
                              TINYGLTF_TYPE_VEC3, nv);
  m.accessors[static_cast<std::size_t>(pa)].minValues = {-0.05, 0.0, 0.0};
  m.accessors[static_cast<std::size_t>(pa)].maxValues = {0.05, 0.01 * joints, 0.0};
  prim.attributes["POSITION"] = pa;
  prim.attributes["JOINTS_0"] = add_accessor(add_view(jts.data(), jts.size() * 2),
                                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, nv);
  prim.attributes["WEIGHTS_0"] = add_accessor(add_view(wts.data(), wts.size() * 4),
                                              TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, nv);
  prim.indices = add_accessor(add_view(idx.data(), idx.size() * 4), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                              TINYGLTF_TYPE_SCALAR, idx.size());
  const int dview = add_view(deltas.data(), deltas.size() * 4);
  for (int t = 0; t < targets; ++t) {
    const int acc = add_accessor(dview, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv,
                                 static_cast<std::size_t>(t) * nv * 12);
    m.accessors[static_cast<std::size_t>(acc)].minValues = {0.0, 0.0, 0.0};
    m.accessors[static_cast<std::size_t>(acc)].maxValues = {t == 70 ? 0.05 : 0.0, 0.0, 0.0};
    prim.targets.push_back({{"POSITION", acc}});
  }
  tg::Mesh mesh;
  mesh.name = "Strip";
  mesh.primitives.push_back(prim);
  mesh.weights.assign(static_cast<std::size_t>(targets), 0.0);
  m.meshes.push_back(mesh);
  tg::Skin skin;
  skin.inverseBindMatrices = add_accessor(add_view(ibm.data(), ibm.size() * 4), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                          TINYGLTF_TYPE_MAT4, static_cast<std::size_t>(joints));
  for (int j = 0; j < joints; ++j) {
    tg::Node n;
    n.name = "J" + std::to_string(j);
    n.translation = {0.0, j == 0 ? 0.0 : 0.01, 0.0};
    if (j + 1 < joints) n.children = {j + 1};
    m.nodes.push_back(n);
    skin.joints.push_back(j);
  }
  m.skins.push_back(skin);
  tg::Node holder;
  holder.mesh = 0;
  holder.skin = 0;
  m.nodes.push_back(holder);
  tg::Scene scene;
  scene.nodes = {0, joints};
  m.scenes.push_back(scene);
  m.buffers.push_back(buffer);
  m.asset.version = "2.0";
  std::ostringstream out;
  tg::TinyGLTF io;
  io.WriteGltfSceneToStream(&m, out, false, true);
  const std::string s = out.str();
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

TEST_F(RenderGolden, SkinOf300JointsAndMeshOf80MorphTargets) {
  const std::vector<std::uint8_t> glb = big_rig_glb(300, 80);
  auto a = load_avatar_from_memory(glb, "big rig");
  ASSERT_TRUE(a) << a.error().to_string();
  ASSERT_EQ(a->skins[0].joints.size(), 300u);
  ASSERT_EQ(a->meshes[0].target_count(), 80u);
  RenderOptions o;
  o.camera.framing = CameraOptions::Framing::full_body;
  AvatarPose pose = AvatarPose::rest(*a);
  const Image rest = render(*a, pose, o);
  for (int j = 150; j < 300; ++j)
    pose.locals[static_cast<std::size_t>(a->find_node("J" + std::to_string(j)))].rotation =
        glm::angleAxis(0.02f, glm::vec3(0, 0, 1));
  pose.weights[0][70] = 1.0f;
  FrameStats stats;
  const Image bent = render(*a, pose, o, &stats);
  EXPECT_EQ(stats.skinned_joints, 300u);
  EXPECT_EQ(stats.active_morph_targets, 1u);
  // The upper half of the strip bends (joint matrices 150..299 reach the shader) and shifts 5 cm
  // (target 70): many pixels change.
  std::size_t changed = 0;
  for (std::size_t i = 0; i < rest.rgba.size(); i += 4) changed += rest.rgba[i] != bent.rgba[i] ? 1 : 0;
  EXPECT_GT(changed, 500u);
  (void)write_png(std::filesystem::path(SIGNCOM_BINARY_DIR) / "big_rig_rest.png", rest);
  (void)write_png(std::filesystem::path(SIGNCOM_BINARY_DIR) / "big_rig_bent.png", bent);
}

TEST_F(RenderGolden, FrameLoopAllocatesNothingAfterWarmUp) {
  const Skeleton corpus = synth::make_signer_skeleton();
  auto a = load_avatar(kSigner);
  ASSERT_TRUE(a);
  auto rt = Retargeter::create(corpus, *a, RigMap::same_names(corpus));
  ASSERT_TRUE(rt);
  auto r = Renderer::create(*a, kW, kH, RenderOptions{});
  ASSERT_TRUE(r);
  std::vector<glm::quat> rot(corpus.joint_count(), glm::quat(1, 0, 0, 0));
  AvatarPose pose = AvatarPose::rest(*a);
  Image img;
  auto frame = [&](int i) {
    rot[5] = glm::angleAxis(0.01f * static_cast<float>(i), glm::vec3(0, 1, 0));
    pose.weights[1][24] = 0.5f;
    rt->apply(rot, corpus.offsets, pose);
    r->draw(pose, display_->framebuffer());
    r->read_back(display_->framebuffer(), img);
    (void)display_->present();
  };
  frame(0);
  // Counts C++ allocations of the whole process (Mesa allocates with malloc, not counted).
  const test::AllocationScope allocations;
  for (int i = 1; i < 5; ++i) frame(i);
  EXPECT_EQ(allocations.total_count(), 0u);
}

}  // namespace
}  // namespace signcom::render
