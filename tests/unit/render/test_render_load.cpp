// Avatar loading, pose evaluation, retargeting and image outputs (no GL needed).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <algorithm>
#include <array>
#include <sstream>

#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <gtest/gtest.h>
#include <signcom/gltf/tiny_gltf.h>  // tinygltf under the project's private namespace (signcom::gltf)
#include <glm/gtc/quaternion.hpp>

#include "signcom/render/avatar.h"
#include "signcom/render/image.h"
#include "signcom/render/pose.h"
#include "signcom/render/retarget.h"
#include "signcom/synth/face_rig.h"
#include "signcom/synth/skeleton.h"
#include "tolerances.h"

namespace signcom::render {
namespace {

const std::string kData = SIGNCOM_TEST_DATA;
const std::string kSigner = std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatar/signer.glb";
const std::string kRobot = kData + "/gltf/RobotExpressive.glb";

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

Result<Avatar> load_text(const std::string& text) {
  return load_avatar_from_memory(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()), "mutated");
}

TEST(AvatarLoad, SignerHasSkinMeshesAndSparseMorphTargets) {
  auto a = load_avatar(kSigner);
  ASSERT_TRUE(a) << a.error().to_string();
  ASSERT_EQ(a->skins.size(), 1u);
  EXPECT_EQ(a->skins[0].joints.size(), 62u);
  EXPECT_EQ(a->meshes.size(), 4u);
  const Mesh& head = a->meshes[1];
  EXPECT_EQ(head.name, "SignerHead");
  ASSERT_EQ(head.target_count(), 52u);
  EXPECT_EQ(head.target_names[0], "eyeBlinkLeft");
  EXPECT_EQ(head.target_names[51], "tongueOut");
  // Sparse targets expanded: jawOpen moves many skin vertices, and not all of them.
  const int jaw = static_cast<int>(std::find(head.target_names.begin(), head.target_names.end(), "jawOpen") -
                                   head.target_names.begin());
  const Primitive& skin = head.primitives[0];
  std::size_t moved = 0;
  for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
    moved += glm::length(skin.morph_positions[static_cast<std::size_t>(jaw) * skin.vertex_count() + v]) > 1e-5f ? 1 : 0;
  }
  EXPECT_GT(moved, 100u);
  EXPECT_LT(moved, skin.vertex_count());
  for (const Mesh& m : a->meshes)
    for (const Primitive& p : m.primitives) EXPECT_TRUE(p.skinned) << m.name;
}

TEST(AvatarLoad, RobotExpressiveHasTwoSkinsAnimationsAndMorphs) {
  auto a = load_avatar(kRobot);
  ASSERT_TRUE(a) << a.error().to_string();
  ASSERT_EQ(a->skins.size(), 2u);
  EXPECT_EQ(a->skins[0].joints.size(), 43u);
  EXPECT_EQ(a->animations.size(), 14u);
  const int wave = a->find_animation("Wave");
  ASSERT_NE(wave, kNone);
  EXPECT_GT(a->animations[static_cast<std::size_t>(wave)].duration, 1.0f);
  const int head = a->find_node("Head");
  ASSERT_NE(head, kNone);
  bool found = false;
  for (const Mesh& m : a->meshes) {
    if (m.name == "Head") {
      found = true;
      ASSERT_EQ(m.target_names.size(), 3u);
      EXPECT_EQ(m.target_names[0], "Angry");
      EXPECT_EQ(m.target_names[2], "Sad");
    }
  }
  EXPECT_TRUE(found);
  // Parents first whatever the file's order.
  for (std::size_t i = 0; i < a->nodes.size(); ++i) EXPECT_LT(a->nodes[i].parent, static_cast<int>(i));
}

TEST(AvatarLoad, KhronosSimpleSkinAndSimpleMorph) {
  auto skin = load_avatar(kData + "/gltf/SimpleSkin.gltf");
  ASSERT_TRUE(skin) << skin.error().to_string();
  ASSERT_EQ(skin->skins.size(), 1u);
  EXPECT_EQ(skin->skins[0].joints.size(), 2u);
  ASSERT_EQ(skin->animations.size(), 1u);
  auto morph = load_avatar(kData + "/gltf/SimpleMorph.gltf");
  ASSERT_TRUE(morph) << morph.error().to_string();
  ASSERT_EQ(morph->meshes.size(), 1u);
  EXPECT_EQ(morph->meshes[0].target_count(), 2u);
  EXPECT_EQ(morph->meshes[0].default_weights[0], 0.5f);
  // The weights animation writes the mesh's weights.
  AvatarPose pose = AvatarPose::rest(*morph);
  sample_animation(*morph, 0, 1.0f, pose);
  EXPECT_NE(pose.weights[0][0], 0.5f);
}

TEST(AvatarLoad, ErrorsNameWhatIsUnsupported) {
  const std::string base = read_text(kData + "/gltf/SimpleSkin.gltf");
  ASSERT_FALSE(base.empty());
  {
    std::string t = base;
    t.insert(t.find('{') + 1, "\"extensionsRequired\":[\"KHR_texture_basisu\"],");
    auto a = load_text(t);
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::unsupported);
    EXPECT_NE(a.error().message.find("KHR_texture_basisu"), std::string::npos);
  }
  {
    std::string t = base;
    const std::size_t at = t.find("\"attributes\"");
    ASSERT_NE(at, std::string::npos);
    t.insert(at, "\"mode\":1,");
    auto a = load_text(t);
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::unsupported);
    EXPECT_NE(a.error().message.find("mode 1"), std::string::npos) << a.error().to_string();
  }
  {
    auto a = load_text("{ not json");
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::syntax);
  }
  {
    auto a = load_avatar(kData + "/gltf/does-not-exist.glb");
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::io);
  }
}

// SimpleSkin re-encoded with KHR_draco_mesh_compression (libdraco encoder, lossless floats): the
// decoded triangles carry the same positions, joints and weights corner by corner.
TEST(AvatarLoad, DracoCompressedPrimitiveDecodes) {
  auto plain = load_avatar(kData + "/gltf/SimpleSkin.gltf");
  ASSERT_TRUE(plain);
  const Primitive& ref = plain->meshes[0].primitives[0];
  tinygltf::TinyGLTF io;
  tinygltf::Model m;
  std::string err;
  std::string warn;
  ASSERT_TRUE(io.LoadASCIIFromFile(&m, &err, &warn, kData + "/gltf/SimpleSkin.gltf")) << err;
  const int faces = static_cast<int>(ref.indices.size() / 3);
  draco::TriangleSoupMeshBuilder b;
  b.Start(faces);
  const int pa = b.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int ja = b.AddAttribute(draco::GeometryAttribute::GENERIC, 4, draco::DT_UINT16);
  const int wa = b.AddAttribute(draco::GeometryAttribute::GENERIC, 4, draco::DT_FLOAT32);
  for (int f = 0; f < faces; ++f) {
    const std::uint32_t* c = &ref.indices[static_cast<std::size_t>(f) * 3];
    const draco::FaceIndex fi(static_cast<std::uint32_t>(f));
    b.SetAttributeValuesForFace(pa, fi, &ref.positions[c[0]], &ref.positions[c[1]], &ref.positions[c[2]]);
    b.SetAttributeValuesForFace(ja, fi, &ref.joints[c[0]], &ref.joints[c[1]], &ref.joints[c[2]]);
    b.SetAttributeValuesForFace(wa, fi, &ref.weights[c[0]], &ref.weights[c[1]], &ref.weights[c[2]]);
  }
  std::unique_ptr<draco::Mesh> mesh = b.Finalize();
  ASSERT_NE(mesh, nullptr);
  draco::Encoder enc;
  draco::EncoderBuffer encoded;
  ASSERT_TRUE(enc.EncodeMeshToBuffer(*mesh, &encoded).ok());
  std::vector<unsigned char>& buf = m.buffers[0].data;
  while (buf.size() % 4 != 0) buf.push_back(0);
  tinygltf::BufferView bv;
  bv.buffer = 0;
  bv.byteOffset = buf.size();
  bv.byteLength = encoded.size();
  buf.insert(buf.end(), encoded.data(), encoded.data() + encoded.size());
  m.bufferViews.push_back(bv);
  tinygltf::Primitive& prim = m.meshes[0].primitives[0];
  tinygltf::Value::Object attrs;
  attrs["POSITION"] = tinygltf::Value(static_cast<int>(mesh->attribute(pa)->unique_id()));
  attrs["JOINTS_0"] = tinygltf::Value(static_cast<int>(mesh->attribute(ja)->unique_id()));
  attrs["WEIGHTS_0"] = tinygltf::Value(static_cast<int>(mesh->attribute(wa)->unique_id()));
  tinygltf::Value::Object ext;
  ext["bufferView"] = tinygltf::Value(static_cast<int>(m.bufferViews.size() - 1));
  ext["attributes"] = tinygltf::Value(attrs);
  prim.extensions["KHR_draco_mesh_compression"] = tinygltf::Value(ext);
  for (const char* a : {"POSITION", "JOINTS_0", "WEIGHTS_0"}) {
    m.accessors[static_cast<std::size_t>(prim.attributes[a])].bufferView = -1;
    m.accessors[static_cast<std::size_t>(prim.attributes[a])].count = mesh->num_points();
  }
  m.accessors[static_cast<std::size_t>(prim.indices)].bufferView = -1;
  m.extensionsUsed.push_back("KHR_draco_mesh_compression");
  m.extensionsRequired.push_back("KHR_draco_mesh_compression");
  std::ostringstream glb;
  ASSERT_TRUE(io.WriteGltfSceneToStream(&m, glb, false, true));
  const std::string bytes = glb.str();
  auto a = load_avatar_from_memory(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), "draco");
  ASSERT_TRUE(a) << a.error().to_string();
  const Primitive& got = a->meshes[0].primitives[0];
  ASSERT_EQ(got.indices.size(), ref.indices.size());
  EXPECT_TRUE(got.skinned);
  // Draco reorders faces and rotates corners: compare triangles as a sorted list, each rotated so
  // that its smallest corner comes first (the winding is kept).
  auto triangles = [](const Primitive& p) {
    using Corner = std::array<float, 11>;
    std::vector<std::array<Corner, 3>> out;
    for (std::size_t f = 0; f + 2 < p.indices.size(); f += 3) {
      std::array<Corner, 3> t;
      for (std::size_t c = 0; c < 3; ++c) {
        const std::uint32_t v = p.indices[f + c];
        t[c] = {p.positions[v].x, p.positions[v].y, p.positions[v].z, float(p.joints[v].x), float(p.joints[v].y),
                float(p.joints[v].z), float(p.joints[v].w), p.weights[v].x, p.weights[v].y, p.weights[v].z, p.weights[v].w};
      }
      std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
      out.push_back(t);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(triangles(got), triangles(ref));
  // Damaged Draco bytes: a decode error, not a crash.
  for (std::size_t i = bv.byteOffset + 5; i < bv.byteOffset + std::min<std::size_t>(bv.byteLength, 40); ++i) buf[i] ^= 0x33;
  std::ostringstream damaged;
  ASSERT_TRUE(io.WriteGltfSceneToStream(&m, damaged, false, true));
  const std::string dbytes = damaged.str();
  auto bad = load_avatar_from_memory(std::span(reinterpret_cast<const std::uint8_t*>(dbytes.data()), dbytes.size()), "draco");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::decode) << bad.error().to_string();
}

TEST(AvatarLoad, TruncatedAndDamagedGlbNeverCrash) {
  std::ifstream in(kRobot, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  for (std::size_t n : {std::size_t{0}, std::size_t{3}, std::size_t{12}, std::size_t{20}, std::size_t{200},
                        bytes.size() / 2, bytes.size() - 1}) {
    auto a = load_avatar_from_memory(std::span(bytes.data(), n), "truncated");
    EXPECT_FALSE(a) << n;
  }
  // Flip bytes across the JSON chunk: errors or a valid avatar, never a crash.
  std::vector<std::uint8_t> damaged = bytes;
  for (std::size_t i = 20; i < 4000; i += 37) {
    damaged[i] ^= 0x5a;
    (void)load_avatar_from_memory(damaged, "damaged");
    damaged[i] = bytes[i];
  }
}

TEST(Retarget, SignerSkeletonCopiesLocalRotations) {
  const Skeleton corpus = synth::make_signer_skeleton();
  auto a = load_avatar(kSigner);
  ASSERT_TRUE(a);
  auto map = RigMap::guess(corpus, *a);
  ASSERT_TRUE(map);
  auto r = Retargeter::create(corpus, *a, *map);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_TRUE(r->report().corpus_unmapped.empty());
  std::vector<glm::quat> rot(corpus.joint_count(), glm::quat(1, 0, 0, 0));
  std::vector<glm::vec3> tr(corpus.offsets);
  for (std::size_t j = 0; j < rot.size(); ++j) rot[j] = glm::angleAxis(0.1f * static_cast<float>(j % 7), glm::normalize(glm::vec3(1, 2, 3)));
  tr[0] += glm::vec3(5.0f, -2.0f, 1.0f);  // centimetres
  AvatarPose pose = AvatarPose::rest(*a);
  r->apply(rot, tr, pose);
  for (std::size_t j = 0; j < rot.size(); ++j) {
    const int n = a->find_node(corpus.names[j]);
    ASSERT_NE(n, kNone);
    const glm::quat q = pose.locals[static_cast<std::size_t>(n)].rotation;
    EXPECT_NEAR(std::abs(glm::dot(q, rot[j])), 1.0f, test::kRetargetIdentity) << corpus.names[j];
  }
  const glm::vec3 root = pose.locals[static_cast<std::size_t>(a->find_node(corpus.names[0]))].translation;
  const glm::vec3 expect = corpus.offsets[0] * 0.01f + glm::vec3(0.05f, -0.02f, 0.01f);
  EXPECT_NEAR(root.x, expect.x, 1e-5f);
  EXPECT_NEAR(root.y, expect.y, 1e-5f);
}

TEST(Retarget, RobotExpressiveTakesTheCorpusTPose) {
  const Skeleton corpus = synth::make_signer_skeleton();
  auto a = load_avatar(kRobot);
  ASSERT_TRUE(a);
  auto map = RigMap::guess(corpus, *a);
  ASSERT_TRUE(map);
  auto r = Retargeter::create(corpus, *a, *map);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_GE(r->report().mapped.size(), 30u);
  EXPECT_TRUE(r->report().missing_in_avatar.empty());
  std::vector<glm::quat> rot(corpus.joint_count(), glm::quat(1, 0, 0, 0));
  AvatarPose pose = AvatarPose::rest(*a);
  r->apply(rot, corpus.offsets, pose);
  std::vector<glm::mat4> world(a->nodes.size());
  world_matrices(*a, pose, world);
  auto pos = [&](const char* n) { return glm::vec3(world[static_cast<std::size_t>(a->find_node(n))][3]); };
  // Corpus bind pose = T-pose: the robot's left forearm points along +X, its spine up.
  const glm::vec3 fore = glm::normalize(pos("LowerArm.L") - pos("UpperArm.L"));
  EXPECT_GT(fore.x, 0.98f);
  const glm::vec3 fore_r = glm::normalize(pos("LowerArm.R") - pos("UpperArm.R"));
  EXPECT_LT(fore_r.x, -0.98f);
  const glm::vec3 spine = glm::normalize(pos("Neck") - pos("Abdomen"));
  EXPECT_GT(spine.y, 0.98f);
}

TEST(Retarget, FaceBindingReportsWhatTheAvatarLacks) {
  std::vector<std::string> names;
  for (std::string_view n : synth::arkit_blendshape_names()) names.emplace_back(n);
  auto signer = load_avatar(kSigner);
  ASSERT_TRUE(signer);
  const FaceBinding b = FaceBinding::create(*signer, names);
  EXPECT_TRUE(b.missing().empty());
  std::vector<float> w(names.size(), 0.0f);
  w[0] = 0.75f;
  AvatarPose pose = AvatarPose::rest(*signer);
  b.apply(w, pose);
  EXPECT_EQ(pose.weights[1][0], 0.75f);
  auto robot = load_avatar(kRobot);
  ASSERT_TRUE(robot);
  EXPECT_EQ(FaceBinding::create(*robot, names).missing().size(), 52u);
}

TEST(Image, PngRoundTripPsnrAndContactSheet) {
  Image img{4, 2, std::vector<std::uint8_t>(4 * 2 * 4)};
  for (std::size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = static_cast<std::uint8_t>(i * 7);
  const auto path = std::filesystem::temp_directory_path() / "signcom_render_png_test.png";
  ASSERT_TRUE(write_png(path, img));
  auto back = read_png(path);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->rgba, img.rgba);
  EXPECT_TRUE(std::isinf(*psnr(img, *back)));
  back->rgba[0] = static_cast<std::uint8_t>(back->rgba[0] + 10);
  EXPECT_NEAR(*psnr(img, *back), 10.0 * std::log10(255.0 * 255.0 / (100.0 / 24.0)), 1e-9);
  std::filesystem::remove(path);
  const Image frames[3] = {img, img, img};
  auto sheet = contact_sheet(frames, 0, 1);
  ASSERT_TRUE(sheet);
  EXPECT_EQ(sheet->width, 3 * 4 + 4);
  EXPECT_EQ(sheet->height, 2 + 2);
  Image other{2, 2, std::vector<std::uint8_t>(16)};
  const Image mixed[2] = {img, other};
  EXPECT_EQ(contact_sheet(mixed).error().code, ErrorCode::mismatch);
}

TEST(Image, Y4mIsBt601LimitedRange420) {
  std::uint8_t y, cb, cr;
  rgb_to_ycbcr601(255, 255, 255, y, cb, cr);
  EXPECT_EQ(y, 235);
  EXPECT_EQ(cb, 128);
  EXPECT_EQ(cr, 128);
  rgb_to_ycbcr601(0, 0, 0, y, cb, cr);
  EXPECT_EQ(y, 16);
  rgb_to_ycbcr601(255, 0, 0, y, cb, cr);
  EXPECT_EQ(y, 81);   // 16 + 65.481
  EXPECT_EQ(cr, 240);
  const auto path = std::filesystem::temp_directory_path() / "signcom_render_test.y4m";
  auto w = Y4mWriter::open(path, 4, 2, 25, 1);
  ASSERT_TRUE(w);
  Image red{4, 2, std::vector<std::uint8_t>(32)};
  for (std::size_t i = 0; i < 32; i += 4) red.rgba[i] = 255;
  ASSERT_TRUE(w->write(red));
  ASSERT_TRUE(w->write(red));
  ASSERT_TRUE(w->close());
  const std::string bytes = read_text(path.string());
  const std::string header = "YUV4MPEG2 W4 H2 F25:1 Ip A1:1 C420jpeg\n";
  ASSERT_EQ(bytes.size(), header.size() + 2 * (6 + 8 + 2 + 2));
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[header.size() + 6]), 81);
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[header.size() + 6 + 8 + 2]), 240);  // Cr of block 0
  EXPECT_FALSE(Y4mWriter::open(path, 3, 2, 25, 1));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace signcom::render
