// Avatar loading, pose evaluation, retargeting and image outputs (no GL needed).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <algorithm>
#include <array>
#include <functional>
#include <sstream>
#include <tuple>
#include <vector>

#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <gtest/gtest.h>
#include <signcom/gltf/tiny_gltf.h>  // tinygltf under the project's private namespace (signcom::gltf)
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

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
  return load_avatar_from_memory(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                                 "mutated");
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
    moved +=
        glm::length(skin.morph_positions[static_cast<std::size_t>(jaw) * skin.vertex_count() + v]) > 1e-5f
            ? 1
            : 0;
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
  auto a = load_avatar_from_memory(
      std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), "draco");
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
        t[c] = {p.positions[v].x,     p.positions[v].y,     p.positions[v].z,     float(p.joints[v].x),
                float(p.joints[v].y), float(p.joints[v].z), float(p.joints[v].w), p.weights[v].x,
                p.weights[v].y,       p.weights[v].z,       p.weights[v].w};
      }
      std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
      out.push_back(t);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(triangles(got), triangles(ref));
  // Damaged Draco bytes: a decode error, not a crash.
  for (std::size_t i = bv.byteOffset + 5; i < bv.byteOffset + std::min<std::size_t>(bv.byteLength, 40); ++i)
    buf[i] ^= 0x33;
  std::ostringstream damaged;
  ASSERT_TRUE(io.WriteGltfSceneToStream(&m, damaged, false, true));
  const std::string dbytes = damaged.str();
  auto bad = load_avatar_from_memory(
      std::span(reinterpret_cast<const std::uint8_t*>(dbytes.data()), dbytes.size()), "draco");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::decode) << bad.error().to_string();
}

TEST(AvatarLoad, TruncatedAndDamagedGlbNeverCrash) {
  std::ifstream in(kRobot, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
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

// --- Real avatars with glTF-Transform's extensions, and their failure modes ---------------------

const std::string kValidWhite =
    std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatars/VALID_White_F_1_Casual.glb";
const std::string kValidBlack = std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatars/VALID_Black_M_1_Busi.glb";
const std::string kGodette = kData + "/gltf/Godette_vrm_v4.vrm";
const std::string kMeshoptFilters = kData + "/gltf/MeshoptFilters.glb";

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A GLB's JSON and BIN chunks, for tests that damage one of them (inputs are well-formed GLBs).
struct GlbParts {
  nlohmann::json json;
  std::vector<std::uint8_t> bin;
};

std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}

GlbParts split_glb(const std::vector<std::uint8_t>& b) {
  const std::uint32_t json_length = u32_at(b, 12);
  GlbParts out;
  out.json = nlohmann::json::parse(b.begin() + 20, b.begin() + 20 + json_length);
  const std::size_t bin_at = 20 + json_length;
  out.bin.assign(b.begin() + static_cast<std::ptrdiff_t>(bin_at + 8),
                 b.begin() + static_cast<std::ptrdiff_t>(bin_at + 8 + u32_at(b, bin_at)));
  return out;
}

std::vector<std::uint8_t> join_glb(const GlbParts& parts) {
  std::string text = parts.json.dump();
  while (text.size() % 4 != 0) text.push_back(' ');
  std::vector<std::uint8_t> bin = parts.bin;
  while (bin.size() % 4 != 0) bin.push_back(0);
  std::vector<std::uint8_t> out;
  auto put = [&](std::size_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  out.insert(out.end(), {'g', 'l', 'T', 'F'});
  put(2);
  put(28 + text.size() + bin.size());
  put(text.size());
  put(0x4E4F534Au);
  out.insert(out.end(), text.begin(), text.end());
  put(bin.size());
  put(0x004E4942u);
  out.insert(out.end(), bin.begin(), bin.end());
  return out;
}

Result<Avatar> load_parts(const GlbParts& parts) {
  return load_avatar_from_memory(join_glb(parts), "damaged.glb");
}

struct MeshCounts {
  const char* name;
  std::size_t vertices;
  std::size_t indices;
  std::size_t targets;
};

// Counts as the files' own accessors declare them (read with Python's json module); every value
// behind them is compared with an independent decoder by test_render_avatar_oracle.
TEST(AvatarLoad, ValidAvatarsLoadWithMeshoptQuantizationAndWebp) {
  const std::vector<MeshCounts> white = {
      {"H_DDS_HighRes", 22102, 125376, 65}, {"h_L_eye", 201, 1140, 0},
      {"h_L_gland", 138, 672, 0},           {"h_R_eye", 201, 1140, 0},
      {"h_R_gland", 138, 672, 0},           {"h_TeethDown", 4737, 24528, 31},
      {"h_TeethUp", 4380, 22644, 0},        {"h_wig", 4863, 28188, 0}};
  const std::vector<MeshCounts> black = {
      {"H_DDS_HighRes", 22249, 125376, 65}, {"h_L_eye", 201, 1140, 0},
      {"h_L_gland", 138, 672, 0},           {"h_R_eye", 201, 1140, 0},
      {"h_R_gland", 138, 672, 0},           {"h_TeethDown", 4737, 24528, 31},
      {"h_TeethUp", 4380, 22644, 0}};
  for (const auto& [file, counts, images, nodes] :
       {std::tuple{kValidWhite, white, 3u, 92u}, std::tuple{kValidBlack, black, 2u, 91u}}) {
    auto a = load_avatar(file);
    ASSERT_TRUE(a) << a.error().to_string();
    EXPECT_EQ(a->nodes.size(), nodes) << file;
    ASSERT_EQ(a->meshes.size(), counts.size()) << file;
    for (std::size_t m = 0; m < counts.size(); ++m) {
      const Mesh& mesh = a->meshes[m];
      EXPECT_EQ(mesh.name, counts[m].name);
      ASSERT_EQ(mesh.primitives.size(), 1u);
      const Primitive& p = mesh.primitives[0];
      EXPECT_EQ(p.vertex_count(), counts[m].vertices) << mesh.name;
      EXPECT_EQ(p.indices.size(), counts[m].indices) << mesh.name;
      EXPECT_EQ(mesh.target_count(), counts[m].targets) << mesh.name;
      EXPECT_TRUE(p.skinned) << mesh.name;
      // SHORT-normalised positions stay in [-1, 1]: the node's scale (0.01) makes them metres.
      for (const glm::vec3& v : p.positions)
        ASSERT_LE(std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}), 1.0f);
    }
    const Mesh& head = a->meshes[0];
    EXPECT_EQ(head.target_names[0], "h_expressions.AE_AA_h");
    // BYTE/SHORT-normalised morph deltas: the jaw-open viseme moves part of the head.
    const Primitive& hp = head.primitives[0];
    std::size_t moved = 0;
    for (std::size_t v = 0; v < hp.vertex_count(); ++v)
      moved += glm::length(hp.morph_positions[v]) > 1e-4f ? 1 : 0;
    EXPECT_GT(moved, 100u);
    EXPECT_LT(moved, hp.vertex_count());
    const int head_node = a->find_node("H_DDS_HighRes");
    ASSERT_NE(head_node, kNone);
    EXPECT_NEAR(a->nodes[static_cast<std::size_t>(head_node)].rest.scale.x, 0.01f, 1e-6f);
    // EXT_texture_webp: the body material's colour and normal map, the normal map stored as data.
    ASSERT_EQ(a->images.size(), images);
    const Material& body = a->materials[0];
    EXPECT_EQ(body.name, "_Body");
    ASSERT_NE(body.base_color_image, kNone);
    ASSERT_NE(body.normal_image, kNone);
    EXPECT_NE(body.base_color_image, body.normal_image);
    EXPECT_TRUE(a->images[static_cast<std::size_t>(body.base_color_image)].srgb);
    EXPECT_FALSE(a->images[static_cast<std::size_t>(body.normal_image)].srgb);
    EXPECT_EQ(body.normal_scale, 1.0f);
    for (const ImageRgba8& img : a->images) {
      EXPECT_EQ(img.width, 2048);
      EXPECT_EQ(img.pixels.size(),
                static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 4);
    }
  }
}

TEST(AvatarLoad, GodetteVrmTexturesAndTransforms) {
  auto a = load_avatar(kGodette);
  ASSERT_TRUE(a) << a.error().to_string();
  ASSERT_EQ(a->meshes.size(), 2u);
  EXPECT_EQ(a->meshes[0].name, "FaceMesh");
  EXPECT_EQ(a->meshes[0].target_count(), 15u);
  EXPECT_EQ(a->meshes[1].primitives.size(), 3u);
  ASSERT_EQ(a->materials.size(), 4u);
  // Face and Body carry an identity KHR_texture_transform on the palette texture.
  for (int m : {0, 1}) {
    const Material& mat = a->materials[static_cast<std::size_t>(m)];
    EXPECT_EQ(mat.base_color_image, 0);
    EXPECT_EQ(mat.base_uv_offset, glm::vec2(0.0f));
    EXPECT_EQ(mat.base_uv_scale, glm::vec2(1.0f));
    EXPECT_EQ(mat.base_uv_rotation, 0.0f);
  }
  EXPECT_EQ(a->materials[2].alpha_mode, AlphaMode::blend);
  EXPECT_EQ(a->materials[3].base_color_image, 3);
  ASSERT_EQ(a->images.size(), 5u);  // PNG and JPEG through stb_image
  EXPECT_EQ(a->images[1].width, 1024);
  for (const ImageRgba8& img : a->images) EXPECT_TRUE(img.srgb);
}

// tests/data/gltf/MeshoptFilters.glb (make_meshopt_filters.py says how it was made): every mode
// and filter of EXT_meshopt_compression, quantised attributes, WebP and PNG images. Values are
// checked against the formulas the file was made from.
TEST(AvatarLoad, MeshoptFiltersDecodeToTheirFormulas) {
  auto a = load_avatar(kMeshoptFilters);
  ASSERT_TRUE(a) << a.error().to_string();
  ASSERT_EQ(a->meshes.size(), 1u);
  const Mesh& mesh = a->meshes[0];
  ASSERT_EQ(mesh.primitives.size(), 2u);
  ASSERT_EQ(mesh.target_names, std::vector<std::string>{"lift"});
  const Primitive& p = mesh.primitives[0];
  ASSERT_EQ(p.vertex_count(), 20u);
  const float pos_tol = test::quantised(16, true);
  const float uv_tol = test::quantised(16, false);
  const float delta_tol = test::quantised(8, true);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 5; ++i) {
      const std::size_t v = static_cast<std::size_t>(j * 5 + i);
      const float x = -1.0f + static_cast<float>(i) / 2.0f;
      const float y = -1.0f + 2.0f * static_cast<float>(j) / 3.0f;
      const glm::vec3 n = glm::normalize(glm::vec3(-y / 4.0f, -x / 4.0f, 1.0f));
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(p.positions[v][c], glm::vec3(x, y, x * y / 4.0f)[c], pos_tol) << v;
        EXPECT_NEAR(p.normals[v][c], n[c], test::kMeshoptOct8) << v;
        EXPECT_NEAR(p.morph_positions[v][c], glm::vec3(0.0f, 0.0f, x / 2.0f)[c], delta_tol) << v;
      }
      EXPECT_NEAR(p.uvs[v].x, static_cast<float>(i) / 4.0f, uv_tol);
      EXPECT_NEAR(p.uvs[v].y, static_cast<float>(j) / 3.0f, uv_tol);
    }
  }
  std::vector<std::uint32_t> tris;
  for (std::uint32_t j = 0; j < 3; ++j) {
    for (std::uint32_t i = 0; i < 4; ++i) {
      const std::uint32_t a0 = j * 5 + i, b0 = a0 + 1, c0 = a0 + 5, d0 = a0 + 6;
      tris.insert(tris.end(), {a0, b0, c0, c0, b0, d0});
    }
  }
  // TRIANGLES mode (UNSIGNED_SHORT) keeps the triangles and their order; its encoder may rotate
  // a triangle's corners (the winding is kept): compare each rotated to its smallest corner.
  auto rotated = [](std::vector<std::uint32_t> idx) {
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
      auto first = idx.begin() + static_cast<std::ptrdiff_t>(t);
      std::rotate(first, std::min_element(first, first + 3), first + 3);
    }
    return idx;
  };
  EXPECT_EQ(rotated(p.indices), rotated(tris));
  std::vector<std::uint32_t> reversed;
  for (std::size_t t = tris.size(); t >= 3; t -= 3)
    reversed.insert(reversed.end(), tris.begin() + static_cast<std::ptrdiff_t>(t - 3),
                    tris.begin() + static_cast<std::ptrdiff_t>(t));
  EXPECT_EQ(mesh.primitives[1].indices, reversed);  // INDICES mode (UNSIGNED_INT): exactly as written
  EXPECT_EQ(mesh.primitives[1].positions, p.positions);
  // KHR_mesh_quantization's dequantisation is the node's TRS, kept as is.
  const int grid = a->find_node("Grid");
  ASSERT_NE(grid, kNone);
  EXPECT_EQ(a->nodes[static_cast<std::size_t>(grid)].rest.scale, glm::vec3(0.5f));
  EXPECT_EQ(a->nodes[static_cast<std::size_t>(grid)].rest.translation, glm::vec3(0.0f, 1.0f, 0.0f));
  // QUATERNION and EXPONENTIAL filters on the animation's outputs.
  const int spin = a->find_animation("Spin");
  ASSERT_NE(spin, kNone);
  const Animation& anim = a->animations[static_cast<std::size_t>(spin)];
  ASSERT_EQ(anim.channels.size(), 2u);
  const glm::vec3 axis = glm::normalize(glm::vec3(1.0f, 2.0f, 3.0f));
  for (const AnimationChannel& ch : anim.channels) {
    ASSERT_EQ(ch.times.size(), 5u);
    for (std::size_t k = 0; k < 5; ++k) {
      const float fk = static_cast<float>(k);
      EXPECT_EQ(ch.times[k], fk / 4.0f);
      if (ch.path == AnimationChannel::Path::rotation) {
        const glm::vec4 want(axis * std::sin(fk / 4.0f), std::cos(fk / 4.0f));
        glm::vec4 got(ch.values[k * 4], ch.values[k * 4 + 1], ch.values[k * 4 + 2], ch.values[k * 4 + 3]);
        if (glm::dot(got, want) < 0.0f) got = -got;  // q and -q are the same rotation
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], test::kMeshoptQuat12) << k;
      } else {
        ASSERT_EQ(ch.path, AnimationChannel::Path::translation);
        const glm::vec3 want(1.5f * fk, 0.25f * fk, -2.0f * fk);
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(ch.values[k * 3 + static_cast<std::size_t>(c)], want[c], test::kMeshoptExp16Max8);
      }
    }
  }
  // Materials: KHR_texture_transform, the normal map, and EXT_texture_webp preferred over `source`.
  ASSERT_EQ(a->materials.size(), 2u);
  const Material& checker = a->materials[0];
  EXPECT_EQ(checker.base_color_image, 0);
  EXPECT_EQ(checker.base_uv_offset, glm::vec2(0.25f, 0.5f));
  EXPECT_EQ(checker.base_uv_scale, glm::vec2(2.0f, 3.0f));
  EXPECT_EQ(checker.base_uv_rotation, 0.5f);
  EXPECT_EQ(checker.normal_image, 1);
  EXPECT_EQ(checker.normal_scale, 0.75f);
  EXPECT_EQ(a->materials[1].base_color_image, 0);
  EXPECT_EQ(a->materials[1].normal_image, kNone);
  ASSERT_EQ(a->images.size(), 3u);
  const ImageRgba8& img = a->images[0];  // lossless WebP: exact pixels
  ASSERT_EQ(img.width, 4);
  ASSERT_EQ(img.height, 4);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      const std::size_t at = static_cast<std::size_t>((y * 4 + x) * 4);
      EXPECT_EQ(img.pixels[at], 64 * x);
      EXPECT_EQ(img.pixels[at + 1], 64 * y);
      EXPECT_EQ(img.pixels[at + 2], 32 * (x + y));
      EXPECT_EQ(img.pixels[at + 3], 255 - 16 * x);
    }
  }
  EXPECT_TRUE(img.srgb);
  EXPECT_FALSE(a->images[1].srgb);  // used only as a normal map
  EXPECT_EQ(a->images[1].pixels, (std::vector<std::uint8_t>{128, 128, 255, 255, 128, 128, 255, 255, 128, 128,
                                                            255, 255, 128, 128, 255, 255}));
  EXPECT_EQ(a->images[2].pixels, (std::vector<std::uint8_t>{255, 0, 0, 255}));  // PNG, through stb_image
  EXPECT_TRUE(a->images[2].srgb);
}

// Damaged EXT_meshopt_compression views: a typed error naming the bufferView, never a crash.
TEST(AvatarLoad, CorruptMeshoptViewsNameTheBufferView) {
  const std::vector<std::uint8_t> bytes = read_bytes(kMeshoptFilters);
  ASSERT_FALSE(bytes.empty());
  const GlbParts base = split_glb(bytes);
  auto ext_of = [](GlbParts& g, int view) -> nlohmann::json& {
    return g.json["bufferViews"][static_cast<std::size_t>(view)]["extensions"]["EXT_meshopt_compression"];
  };
  struct Case {
    const char* what;
    std::function<void(GlbParts&)> damage;
    ErrorCode code;
    const char* where;
  };
  const std::vector<Case> cases = {
      {"stream cut short",
       [&](GlbParts& g) { ext_of(g, 0)["byteLength"] = ext_of(g, 0)["byteLength"].get<int>() - 7; },
       ErrorCode::decode, "bufferView 0 "},
      {"byteOffset past the buffer", [&](GlbParts& g) { ext_of(g, 1)["byteOffset"] = g.bin.size() + 4; },
       ErrorCode::out_of_bounds, "bufferView 1 "},
      {"byteLength past the buffer", [&](GlbParts& g) { ext_of(g, 2)["byteLength"] = g.bin.size(); },
       ErrorCode::out_of_bounds, "bufferView 2 "},
      {"count disagrees with byteLength", [&](GlbParts& g) { ext_of(g, 3)["count"] = 21; },
       ErrorCode::mismatch, "bufferView 3 "},
      {"unknown mode", [&](GlbParts& g) { ext_of(g, 0)["mode"] = "POINTS"; }, ErrorCode::bad_value,
       "bufferView 0 "},
      {"unknown filter", [&](GlbParts& g) { ext_of(g, 1)["filter"] = "COLOR"; }, ErrorCode::bad_value,
       "bufferView 1 "},
      {"filter on indices", [&](GlbParts& g) { ext_of(g, 4)["filter"] = "OCTAHEDRAL"; }, ErrorCode::bad_value,
       "bufferView 4 "},
      {"odd stride", [&](GlbParts& g) { ext_of(g, 0)["byteStride"] = 6; }, ErrorCode::bad_value,
       "bufferView 0 "},
      {"negative offset", [&](GlbParts& g) { ext_of(g, 0)["byteOffset"] = -4; }, ErrorCode::bad_value,
       "bufferView 0 "},
      {"compressed data in the fallback buffer", [&](GlbParts& g) { ext_of(g, 0)["buffer"] = 1; },
       ErrorCode::bad_value, "bufferView 0 "},
      {"a view past its fallback buffer", [&](GlbParts& g) { g.json["buffers"][1]["byteLength"] = 100; },
       ErrorCode::out_of_bounds, "bufferView "},
      {"an image in a compressed view", [&](GlbParts& g) { g.json["images"][0]["bufferView"] = 0; },
       ErrorCode::unsupported, "image 0"},
      {"header byte damaged",
       [&](GlbParts& g) { g.bin[ext_of(g, 0)["byteOffset"].get<std::size_t>()] ^= 0x55; }, ErrorCode::decode,
       "bufferView 0 "},
      {"a plain view on the fallback buffer", [&](GlbParts& g) { g.json["bufferViews"][9]["buffer"] = 1; },
       ErrorCode::bad_value, "bufferView 9"},
      {"impossible ratio",
       [&](GlbParts& g) {
         ext_of(g, 0)["byteLength"] = 2;
         ext_of(g, 0)["count"] = 1000;
         g.json["bufferViews"][0]["byteLength"] = 8000;
       },
       ErrorCode::decode, "bufferView 0 "},
  };
  for (const Case& c : cases) {
    GlbParts g = base;
    c.damage(g);
    auto a = load_parts(g);
    ASSERT_FALSE(a) << c.what;
    EXPECT_EQ(a.error().code, c.code) << c.what << ": " << a.error().to_string();
    EXPECT_NE(a.error().where.find(c.where), std::string::npos) << c.what << ": " << a.error().to_string();
  }
  {
    auto a = load_text(base.json.dump());  // the same views in a .gltf: buffer 0 has no data there
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::bad_value) << a.error().to_string();
    EXPECT_NE(a.error().where.find("bufferView 0 EXT_meshopt_compression"), std::string::npos);
  }
  // Cut anywhere or with bytes flipped anywhere: an error or an avatar, never a crash.
  for (std::size_t n = 0; n < bytes.size(); n += 97)
    (void)load_avatar_from_memory(std::span(bytes.data(), n), "cut");
  std::vector<std::uint8_t> damaged = bytes;
  for (std::size_t i = 0; i < damaged.size(); i += 13) {
    damaged[i] ^= 0xa5;
    (void)load_avatar_from_memory(damaged, "flipped");
    damaged[i] = bytes[i];
  }
}

TEST(AvatarLoad, UndecodableImagesNameTheImage) {
  const GlbParts base = split_glb(read_bytes(kMeshoptFilters));
  const auto& view = base.json["bufferViews"][base.json["images"][0]["bufferView"].get<std::size_t>()];
  const auto offset = view["byteOffset"].get<std::size_t>();
  const auto length = view["byteLength"].get<std::size_t>();
  {
    GlbParts g = base;  // a WebP header, then garbage
    for (std::size_t i = offset + 12; i < offset + length; ++i) g.bin[i] = static_cast<std::uint8_t>(i * 37);
    auto a = load_parts(g);
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::decode) << a.error().to_string();
    EXPECT_NE(a.error().where.find("image 0 'checker'"), std::string::npos) << a.error().to_string();
  }
  {
    GlbParts g = base;  // garbage throughout, still declared image/webp
    for (std::size_t i = offset; i < offset + length; ++i) g.bin[i] = static_cast<std::uint8_t>(i * 11);
    auto a = load_parts(g);
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::decode) << a.error().to_string();
    EXPECT_NE(a.error().where.find("image 0 'checker'"), std::string::npos) << a.error().to_string();
  }
  {
    GlbParts g = base;  // the PNG replaced by garbage: stb_image refuses it
    const auto& png = base.json["bufferViews"][base.json["images"][2]["bufferView"].get<std::size_t>()];
    for (std::size_t i = 0; i < png["byteLength"].get<std::size_t>(); ++i)
      g.bin[png["byteOffset"].get<std::size_t>() + i] = 0x42;
    auto a = load_parts(g);
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::decode) << a.error().to_string();
    EXPECT_NE(a.error().where.find("image 2 'fallback'"), std::string::npos) << a.error().to_string();
  }
  {
    GlbParts g = base;  // a texture transform on another TEXCOORD set
    g.json["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"]
          ["texCoord"] = 1;
    auto a = load_parts(g);
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::unsupported) << a.error().to_string();
  }
  {
    GlbParts g = base;  // EXT_texture_webp naming an image that does not exist
    g.json["textures"][0]["extensions"]["EXT_texture_webp"]["source"] = 9;
    auto a = load_parts(g);
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::out_of_bounds) << a.error().to_string();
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
  for (std::size_t j = 0; j < rot.size(); ++j)
    rot[j] = glm::angleAxis(0.1f * static_cast<float>(j % 7), glm::normalize(glm::vec3(1, 2, 3)));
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
  // RobotExpressive's only face targets are three expressions (Angry, Surprised, Sad): the
  // blendshapes that drive them are the only ones used.
  const FaceBinding rb = FaceBinding::create(*robot, names);
  EXPECT_EQ(rb.scheme(), FaceBinding::Scheme::vrm);
  EXPECT_EQ(rb.missing().size(), 52u - 5u);
  EXPECT_EQ(rb.driven_target_count(), 3u);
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
  EXPECT_EQ(y, 81);  // 16 + 65.481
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
