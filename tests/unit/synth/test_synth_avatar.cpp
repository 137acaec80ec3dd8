// The sample avatar and its face rig: the glTF loads back with tinygltf and matches the skeleton,
// the face rig's deformation is nonlinear and its markers lie on the skin, bytes are deterministic.

#include <gtest/gtest.h>
#include <signcom/gltf/tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "signcom/synth/avatar.h"
#include "signcom/synth/face_rig.h"
#include "signcom/synth/skeleton.h"
#include "tolerances.h"

namespace signcom::synth {
namespace {

int shape(std::string_view name) {
  const auto names = arkit_blendshape_names();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

std::vector<float> one_hot(std::string_view name, float w) {
  std::vector<float> weights(kArkitBlendshapeCount, 0.0f);
  weights[static_cast<std::size_t>(shape(name))] = w;
  return weights;
}

glm::vec3 marker(std::string_view name) {
  for (const FaceMarkerSite& m : face_marker_sites()) {
    if (m.name == name) return m.neutral;
  }
  ADD_FAILURE() << "no marker " << name;
  return glm::vec3(0.0f);
}

TEST(FaceRig, HasTheFiftyTwoArkitNamesInAppleOrder) {
  const auto names = arkit_blendshape_names();
  ASSERT_EQ(names.size(), 52u);
  EXPECT_EQ(names.front(), "eyeBlinkLeft");
  EXPECT_EQ(names.back(), "tongueOut");
  EXPECT_EQ(names[17], "jawOpen");
  EXPECT_EQ(std::set<std::string_view>(names.begin(), names.end()).size(), 52u);
}

TEST(FaceRig, FortyThreeMarkersOnTheSkinWithUpperNoseFirst) {
  const auto sites = face_marker_sites();
  ASSERT_EQ(sites.size(), 43u);
  EXPECT_EQ(sites[0].name, "UpperNose");
  std::set<std::string_view> names;
  for (const FaceMarkerSite& m : sites) {
    names.insert(m.name);
    EXPECT_LT(std::abs(face_surface_distance(m.neutral)), test::kFaceSurfaceCm) << m.name;
    EXPECT_GT(m.neutral.z, 0.0f) << m.name << " is not on the front of the head";
  }
  EXPECT_EQ(names.size(), 43u);
  // Left markers are on the signer's left (+X).
  EXPECT_GT(marker("LipCornerL").x, 1.0f);
  EXPECT_LT(marker("LipCornerR").x, -1.0f);
}

TEST(FaceRig, JawOpenMovesOnAnArcNotALine) {
  const glm::vec3 chin = marker("Chin");
  const glm::vec3 full = deform_face_point(chin, one_hot("jawOpen", 1.0f));
  const glm::vec3 half = deform_face_point(chin, one_hot("jawOpen", 0.5f));
  const glm::vec3 linear = chin + 0.5f * (full - chin);
  EXPECT_GT(glm::length(full - chin), 3.0f);
  EXPECT_GT(glm::length(half - linear), 0.15f);  // chord vs arc at the chin, about 0.27 cm
  // A rotation about the hinge axis (+X) keeps the distance to the axis.
  const glm::vec3 hinge = face_layout().jaw_hinge;
  auto axis_distance = [&](const glm::vec3& p) { return std::hypot(p.y - hinge.y, p.z - hinge.z); };
  EXPECT_NEAR(axis_distance(half), axis_distance(chin), 1e-3f);
  EXPECT_LT(full.y, chin.y);
}

TEST(FaceRig, MouthCloseCountersJawOpenOnTheLips) {
  const glm::vec3 lip = marker("LowerLipC");
  std::vector<float> both(kArkitBlendshapeCount, 0.0f);
  both[static_cast<std::size_t>(shape("jawOpen"))] = 1.0f;
  both[static_cast<std::size_t>(shape("mouthClose"))] = 1.0f;
  const glm::vec3 jaw = deform_face_point(lip, one_hot("jawOpen", 1.0f)) - lip;
  const glm::vec3 close = deform_face_point(lip, one_hot("mouthClose", 1.0f)) - lip;
  const glm::vec3 combined = deform_face_point(lip, both) - lip;
  EXPECT_GT(glm::length(combined - (jaw + close)), 0.5f);
  EXPECT_LT(glm::length(combined), glm::length(jaw));
}

TEST(FaceRig, BlinkClosesTheUpperLidOverTheEye) {
  const glm::vec3 lid = marker("UpperLidL");
  const glm::vec3 closed = deform_face_point(lid, one_hot("eyeBlinkLeft", 1.0f));
  EXPECT_LT(closed.y, lid.y - 0.8f);
  EXPECT_GE(glm::length(closed - face_layout().left_eye), face_layout().eye_radius);
  // The right eye's blink leaves the left lid alone.
  EXPECT_EQ(deform_face_point(lid, one_hot("eyeBlinkRight", 1.0f)), lid);
}

TEST(FaceRig, SmileSlidesTheCornerAlongTheSkin) {
  const glm::vec3 corner = marker("LipCornerL");
  const glm::vec3 smiled = deform_face_point(corner, one_hot("mouthSmileLeft", 1.0f));
  EXPECT_GT(smiled.y, corner.y + 0.4f);
  EXPECT_GT(smiled.x, corner.x);
  EXPECT_LT(std::abs(face_surface_distance(smiled)), 0.35f);  // stays near the skin (the bulge lifts it)
}

TEST(FaceRig, OddWeightsDoNotMisbehave) {
  const glm::vec3 p = marker("Chin");
  EXPECT_EQ(deform_face_point(p, std::vector<float>(kArkitBlendshapeCount, 0.0f)), p);
  EXPECT_EQ(deform_face_point(p, std::vector<float>{}), p);
  std::vector<float> bad(kArkitBlendshapeCount, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(deform_face_point(p, bad), p);
  std::vector<float> big(kArkitBlendshapeCount, 0.0f);
  big[static_cast<std::size_t>(shape("jawOpen"))] = 7.0f;  // clamped to 1
  EXPECT_EQ(deform_face_point(p, big), deform_face_point(p, one_hot("jawOpen", 1.0f)));
  std::vector<float> all(kArkitBlendshapeCount, 1.0f);
  const glm::vec3 q = deform_face_point(p, all);
  EXPECT_TRUE(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z));
}

// One generated avatar shared by the tests below (building it takes a few seconds in Debug).
class Avatar : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto glb = build_sample_avatar_glb(SynthAvatarOptions{}, &report_);
    ASSERT_TRUE(glb.has_value());
    bytes_ = new std::vector<std::uint8_t>(std::move(*glb));
    model_ = new tinygltf::Model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    const bool ok = loader.LoadBinaryFromMemory(model_, &err, &warn, bytes_->data(),
                                                static_cast<unsigned int>(bytes_->size()));
    ASSERT_TRUE(ok) << err;
  }
  static void TearDownTestSuite() {
    delete model_;
    delete bytes_;
  }

  // Dense copy of an accessor's floats (sparse substitution applied).
  static std::vector<float> floats(int index) {
    const tinygltf::Accessor& a = model_->accessors.at(static_cast<std::size_t>(index));
    const int n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    std::vector<float> out(a.count * static_cast<std::size_t>(n), 0.0f);
    if (a.bufferView >= 0) {
      const tinygltf::BufferView& v = model_->bufferViews.at(static_cast<std::size_t>(a.bufferView));
      std::memcpy(out.data(), model_->buffers[0].data.data() + v.byteOffset + a.byteOffset,
                  out.size() * sizeof(float));
    }
    if (a.sparse.isSparse) {
      const auto& iv = model_->bufferViews.at(static_cast<std::size_t>(a.sparse.indices.bufferView));
      const auto& vv = model_->bufferViews.at(static_cast<std::size_t>(a.sparse.values.bufferView));
      const auto* idx =
          reinterpret_cast<const std::uint32_t*>(model_->buffers[0].data.data() + iv.byteOffset);
      const auto* val = reinterpret_cast<const float*>(model_->buffers[0].data.data() + vv.byteOffset);
      for (int k = 0; k < a.sparse.count; ++k) {
        for (int c = 0; c < n; ++c)
          out[idx[k] * static_cast<std::size_t>(n) + static_cast<std::size_t>(c)] = val[k * n + c];
      }
    }
    return out;
  }

  static inline SynthAvatarReport report_;
  static inline std::vector<std::uint8_t>* bytes_ = nullptr;
  static inline tinygltf::Model* model_ = nullptr;
};

TEST_F(Avatar, SkinMatchesTheSkeletonWithFingers) {
  const Skeleton skeleton = make_signer_skeleton();
  ASSERT_EQ(model_->skins.size(), 1u);
  const tinygltf::Skin& skin = model_->skins[0];
  ASSERT_EQ(skin.joints.size(), skeleton.joint_count());
  EXPECT_EQ(report_.joints, skeleton.joint_count());
  std::set<std::string> names;
  for (std::size_t i = 0; i < skin.joints.size(); ++i) {
    const tinygltf::Node& node = model_->nodes.at(static_cast<std::size_t>(skin.joints[i]));
    EXPECT_EQ(node.name, skeleton.names[i]);
    names.insert(node.name);
  }
  for (const char* side : {"Left", "Right"}) {
    for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"}) {
      for (int k = 1; k <= 3; ++k) {
        EXPECT_TRUE(names.count(std::string(side) + "Hand" + finger + std::to_string(k)))
            << side << finger << k;
      }
    }
    EXPECT_TRUE(names.count(std::string(side) + "Eye"));
  }
  // Inverse bind matrices undo each joint's bind-pose position (metres, T-pose: no rotation).
  const std::vector<float> ibm = floats(skin.inverseBindMatrices);
  const int hand = skeleton.find("LeftHand");
  glm::vec3 world(0.0f);
  for (int j = hand; j != kNoParent; j = skeleton.parents[static_cast<std::size_t>(j)]) {
    world += skeleton.offsets[static_cast<std::size_t>(j)];
  }
  EXPECT_NEAR(ibm[16 * static_cast<std::size_t>(hand) + 12], -world.x * 0.01f, 1e-6f);
  EXPECT_NEAR(ibm[16 * static_cast<std::size_t>(hand) + 13], -world.y * 0.01f, 1e-6f);
}

TEST_F(Avatar, SkinWeightsSumToOneOverAtMostFourJoints) {
  std::size_t triangles = 0;
  for (const tinygltf::Mesh& mesh : model_->meshes) {
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      triangles += model_->accessors.at(static_cast<std::size_t>(prim.indices)).count / 3;
      const std::vector<float> w = floats(prim.attributes.at("WEIGHTS_0"));
      ASSERT_EQ(w.size() % 4, 0u);
      for (std::size_t v = 0; v < w.size(); v += 4) {
        const float sum = w[v] + w[v + 1] + w[v + 2] + w[v + 3];
        ASSERT_NEAR(sum, 1.0f, test::kSkinWeightSum) << mesh.name << " vertex " << v / 4;
        for (int k = 0; k < 4; ++k) ASSERT_GE(w[v + static_cast<std::size_t>(k)], 0.0f);
      }
    }
  }
  EXPECT_LE(triangles, 60000u);
  EXPECT_EQ(triangles, report_.triangles);
}

TEST_F(Avatar, SomeBodyVerticesBlendSeveralJoints) {
  // Smooth skinning: around the elbows and the spine many vertices have two or more real weights.
  for (const tinygltf::Mesh& mesh : model_->meshes) {
    if (mesh.name != "SignerBody") continue;
    std::size_t blended = 0;
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      const std::vector<float> w = floats(prim.attributes.at("WEIGHTS_0"));
      for (std::size_t v = 0; v < w.size(); v += 4) blended += w[v + 1] > 0.1f ? 1 : 0;
    }
    EXPECT_GT(blended, 1000u);
  }
}

TEST_F(Avatar, HeadHasArkitMorphTargetsNamedInExtras) {
  const tinygltf::Mesh* head = nullptr;
  for (const tinygltf::Mesh& mesh : model_->meshes) {
    if (mesh.name == "SignerHead") head = &mesh;
  }
  ASSERT_NE(head, nullptr);
  ASSERT_TRUE(head->extras.Has("targetNames"));
  const tinygltf::Value& names = head->extras.Get("targetNames");
  ASSERT_GE(names.ArrayLen(), 50u);
  const auto arkit = arkit_blendshape_names();
  for (std::size_t k = 0; k < names.ArrayLen(); ++k)
    EXPECT_EQ(names.Get(static_cast<int>(k)).Get<std::string>(), arkit[k]);
  EXPECT_EQ(head->weights.size(), names.ArrayLen());
  for (const tinygltf::Primitive& prim : head->primitives) {
    ASSERT_EQ(prim.targets.size(), names.ArrayLen());
  }
  // jawOpen moves the skin by centimetres (glTF metres).
  const std::vector<float> jaw = floats(head->primitives[0].targets[17].at("POSITION"));
  float largest = 0.0f;
  for (std::size_t v = 0; v < jaw.size(); v += 3)
    largest = std::max(largest, std::hypot(jaw[v], jaw[v + 1], jaw[v + 2]));
  EXPECT_GT(largest, 0.03f);
  // Every blendshape moves something on the head.
  for (std::size_t k = 0; k < names.ArrayLen(); ++k) {
    float moved = 0.0f;
    for (const tinygltf::Primitive& prim : head->primitives) {
      for (float d : floats(prim.targets[k].at("POSITION"))) moved = std::max(moved, std::abs(d));
    }
    EXPECT_GT(moved, 1e-4f) << arkit[k];
  }
}

TEST_F(Avatar, EyesTurnWithTheEyeJoints) {
  const Skeleton skeleton = make_signer_skeleton();
  const auto left = static_cast<float>(skeleton.find("LeftEye"));
  const auto right = static_cast<float>(skeleton.find("RightEye"));
  for (const tinygltf::Mesh& mesh : model_->meshes) {
    if (mesh.name != "SignerEyes") continue;
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      const tinygltf::Accessor& ja =
          model_->accessors.at(static_cast<std::size_t>(prim.attributes.at("JOINTS_0")));
      ASSERT_EQ(ja.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
      const tinygltf::BufferView& jv = model_->bufferViews.at(static_cast<std::size_t>(ja.bufferView));
      const auto* joints =
          reinterpret_cast<const std::uint16_t*>(model_->buffers[0].data.data() + jv.byteOffset);
      const std::vector<float> w = floats(prim.attributes.at("WEIGHTS_0"));
      for (std::size_t v = 0; v < ja.count; ++v) {
        const auto j = static_cast<float>(joints[4 * v]);
        ASSERT_TRUE(j == left || j == right);
        ASSERT_EQ(w[4 * v], 1.0f);
      }
    }
  }
}

TEST_F(Avatar, BlinkClosesTheUpperLidOverTheWholeEye) {
  // Rays along -Z toward the left eye (metres): in the neutral face the first thing hit at the eye's
  // centre is the eyeball (no skin in front of it); at eyeBlinkLeft = 1 every ray across the eye's
  // opening meets skin in front of the eyeball's surface.
  const tinygltf::Mesh* head = nullptr;
  for (const tinygltf::Mesh& mesh : model_->meshes) {
    if (mesh.name == "SignerHead") head = &mesh;
  }
  ASSERT_NE(head, nullptr);
  const tinygltf::Primitive& skin = head->primitives[0];
  const std::vector<float> pos = floats(skin.attributes.at("POSITION"));
  const auto blink_target = static_cast<std::size_t>(shape("eyeBlinkLeft"));
  const std::vector<float> blink = floats(skin.targets[blink_target].at("POSITION"));
  const tinygltf::Accessor& ia = model_->accessors.at(static_cast<std::size_t>(skin.indices));
  ASSERT_EQ(ia.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  const tinygltf::BufferView& iv = model_->bufferViews.at(static_cast<std::size_t>(ia.bufferView));
  const std::uint8_t* index_bytes = model_->buffers[0].data.data() + iv.byteOffset + ia.byteOffset;
  const auto* idx = reinterpret_cast<const std::uint32_t*>(index_bytes);
  const Skeleton skeleton = make_signer_skeleton();
  glm::vec3 eye(0.0f);
  for (int j = skeleton.find("LeftEye"); j != kNoParent; j = skeleton.parents[static_cast<std::size_t>(j)]) {
    eye += skeleton.offsets[static_cast<std::size_t>(j)] * 0.01f;
  }
  const float eye_front = eye.z + face_layout().eye_radius * 0.01f;
  // Largest z where the ray (x, y, +inf) -> -Z crosses the skin (-inf when it misses).
  auto skin_z = [&](float x, float y, float weight) {
    float best = -std::numeric_limits<float>::infinity();
    auto vertex = [&](std::uint32_t v) {
      return glm::vec3(pos[3 * v] + weight * blink[3 * v], pos[3 * v + 1] + weight * blink[3 * v + 1],
                       pos[3 * v + 2] + weight * blink[3 * v + 2]);
    };
    for (std::size_t t = 0; t + 2 < ia.count; t += 3) {
      const glm::vec3 a = vertex(idx[t]), b = vertex(idx[t + 1]), c = vertex(idx[t + 2]);
      // Barycentric coordinates of (x, y) in the triangle's XY projection.
      const float det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
      if (std::abs(det) < 1e-12f) continue;
      const float u = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) / det;
      const float v = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
      if (u < 0.0f || v < 0.0f || u + v > 1.0f) continue;
      best = std::max(best, a.z + u * (b.z - a.z) + v * (c.z - a.z));
    }
    return best;
  };
  EXPECT_LT(skin_z(eye.x, eye.y, 0.0f), eye_front) << "the open eye is covered";
  for (const auto& [dx, dy] : {std::pair{0.0f, 0.0f},
                               {0.006f, 0.0f},
                               {-0.006f, 0.0f},
                               {0.0f, 0.006f},
                               {0.0f, -0.005f},
                               {0.005f, -0.004f},
                               {-0.005f, 0.004f}}) {
    const float r = face_layout().eye_radius * 0.01f;
    const float eyeball_z = eye.z + std::sqrt(r * r - dx * dx - dy * dy);  // the eyeball's surface there
    EXPECT_GT(skin_z(eye.x + dx, eye.y + dy, 1.0f), eyeball_z) << "open at " << dx << ", " << dy;
  }
}

TEST_F(Avatar, FingersAreClearlySeparate) {
  // The phalanx capsules of neighbouring fingers (rigid to their joints) keep a gap (cm -> m).
  const Skeleton skeleton = make_signer_skeleton();
  std::vector<std::vector<glm::vec3>> by_joint(skeleton.joint_count());
  for (const tinygltf::Mesh& mesh : model_->meshes) {
    if (mesh.name != "SignerBody") continue;
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      const std::vector<float> p = floats(prim.attributes.at("POSITION"));
      const std::vector<float> w = floats(prim.attributes.at("WEIGHTS_0"));
      const auto joints_accessor = static_cast<std::size_t>(prim.attributes.at("JOINTS_0"));
      const tinygltf::Accessor& ja = model_->accessors.at(joints_accessor);
      const tinygltf::BufferView& jv = model_->bufferViews.at(static_cast<std::size_t>(ja.bufferView));
      const std::uint8_t* joint_bytes = model_->buffers[0].data.data() + jv.byteOffset + ja.byteOffset;
      const auto* joints = reinterpret_cast<const std::uint16_t*>(joint_bytes);
      for (std::size_t v = 0; v < ja.count; ++v) {
        if (w[4 * v] == 1.0f && joints[4 * v] < by_joint.size()) {
          by_joint[joints[4 * v]].push_back({p[3 * v], p[3 * v + 1], p[3 * v + 2]});
        }
      }
    }
  }
  const char* fingers[] = {"Index", "Middle", "Ring", "Pinky"};
  for (const char* side : {"Left", "Right"}) {
    for (int f = 0; f + 1 < 4; ++f) {
      for (int k = 1; k <= 3; ++k) {
        auto phalanx = [&](int finger) -> const std::vector<glm::vec3>& {
          const std::string name = std::string(side) + "Hand" + fingers[finger] + std::to_string(k);
          return by_joint[static_cast<std::size_t>(skeleton.find(name))];
        };
        const auto& a = phalanx(f);
        const auto& b = phalanx(f + 1);
        ASSERT_FALSE(a.empty() || b.empty());
        float gap = std::numeric_limits<float>::infinity();
        for (const glm::vec3& p : a) {
          for (const glm::vec3& q : b) gap = std::min(gap, glm::length(p - q));
        }
        EXPECT_GT(gap, 0.001f) << side << fingers[f] << k << " touches its neighbour";
      }
    }
  }
}

TEST_F(Avatar, BytesAreDeterministic) {
  auto again = build_sample_avatar_glb(SynthAvatarOptions{});
  ASSERT_TRUE(again.has_value());
  EXPECT_TRUE(*again == *bytes_);
}

TEST_F(Avatar, CommittedAssetIsUpToDate) {
  std::ifstream in(std::filesystem::path(SIGNCOM_SOURCE_DIR) / "assets/avatar/signer.glb", std::ios::binary);
  ASSERT_TRUE(in.good());
  const std::vector<std::uint8_t> committed((std::istreambuf_iterator<char>(in)),
                                            std::istreambuf_iterator<char>());
  EXPECT_TRUE(committed == *bytes_) << "regenerate: signcom-dbtool synth avatar assets/avatar/signer.glb";
}

TEST(AvatarWrite, WritesAFileAndReportsIoErrors) {
  const auto dir = std::filesystem::temp_directory_path() / "signcom_test_synth_avatar";
  std::filesystem::create_directories(dir);
  auto ok = write_sample_avatar(dir / "signer.glb", SynthAvatarOptions{});
  ASSERT_TRUE(ok.has_value()) << ok.error().to_string();
  EXPECT_EQ(std::filesystem::file_size(dir / "signer.glb"), ok->file_bytes);
  EXPECT_GE(ok->morph_targets, 50u);
  auto bad = write_sample_avatar(dir / "missing" / "dir" / "signer.glb", SynthAvatarOptions{});
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, ErrorCode::io);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace signcom::synth
