// Tests of the BVH reader and writer: a real file (CMU pirouette via three.js), hand-made edge
// cases in tests/data/bvh, a round trip and a robustness sweep.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "signcom/import/bvh.h"
#include "tolerances.h"

namespace signcom::import {
namespace {

using signcom::test::kBvhTextDegrees;
using signcom::test::kQuatFloat;

std::string data_path(const std::string& name) {
  return std::string(SIGNCOM_TEST_DATA) + "/bvh/" + name;
}

std::string slurp(const std::string& name) {
  std::ifstream in(data_path(name), std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return std::move(s).str();
}

BvhFile read_ok(const std::string& name, BvhReadOptions options = {}) {
  auto r = read_bvh_file(data_path(name), options);
  EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().to_string());
  return r ? std::move(*r) : BvhFile{};
}

// The same rotation (q and -q are the same rotation).
void expect_same_rotation(const glm::quat& a, const glm::quat& b, float tol, const std::string& what) {
  const float sign = glm::dot(a, b) < 0.0f ? -1.0f : 1.0f;
  EXPECT_NEAR(a.w, sign * b.w, tol) << what;
  EXPECT_NEAR(a.x, sign * b.x, tol) << what;
  EXPECT_NEAR(a.y, sign * b.y, tol) << what;
  EXPECT_NEAR(a.z, sign * b.z, tol) << what;
}

// Independent method: rotation matrices from glm::rotate, multiplied in the listed order, turned
// into a quaternion by glm::quat_cast. `order` is like "ZXY"; angles in degrees, in that order.
glm::quat matrix_quat(const char* order, double a0, double a1, double a2) {
  const double angles[3] = {a0, a1, a2};
  glm::dmat4 m(1.0);
  for (int i = 0; i < 3; ++i) {
    const glm::dvec3 axis = order[i] == 'X'   ? glm::dvec3(1, 0, 0)
                            : order[i] == 'Y' ? glm::dvec3(0, 1, 0)
                                              : glm::dvec3(0, 0, 1);
    m = glm::rotate(m, glm::radians(angles[i]), axis);
  }
  return glm::quat(glm::quat_cast(glm::dmat3(m)));
}

Error read_err(const std::string& name, BvhReadOptions options = {}) {
  auto r = read_bvh(slurp(name), name, options);
  EXPECT_FALSE(r.has_value()) << name << " should not read";
  return r ? Error{} : r.error();
}

// --- The real file ---------------------------------------------------------------------------

TEST(BvhPirouette, CountsMatchTheDataReadme) {
  const BvhFile f = read_ok("pirouette.bvh");
  const Motion& m = f.motion;
  // /work/shared/data/README.md: 43 joints, 592 frames at 120 fps (frame time 0.008333 s); the file
  // has 14 End Site blocks (grep -c "End Site").
  EXPECT_EQ(m.joint_count(), 43u);
  EXPECT_EQ(m.skeleton.end_sites.size(), 14u);
  EXPECT_EQ(m.frame_count, 592u);
  EXPECT_EQ(f.frames_announced, 592u);
  EXPECT_FALSE(f.truncated);
  EXPECT_NEAR(m.frame_time, 0.008333, 1e-6);
  EXPECT_TRUE(m.skeleton.is_valid());
  EXPECT_EQ(m.rotations.size(), 592u * 43u);
  EXPECT_EQ(m.translations.size(), 592u * 43u);
  for (BodyPart p : m.skeleton.parts) EXPECT_EQ(p, BodyPart::LowerBody);
}

TEST(BvhPirouette, HierarchyAsInTheText) {
  const BvhFile f = read_ok("pirouette.bvh");
  const Skeleton& s = f.motion.skeleton;
  ASSERT_EQ(s.joint_count(), 43u);
  EXPECT_EQ(s.names[0], "hip");
  EXPECT_EQ(s.parents[0], kNoParent);
  EXPECT_EQ(s.names[1], "abdomen");
  EXPECT_EQ(s.parents[1], 0);
  const int head = s.find("head"), neck = s.find("neck"), reye = s.find("rightEye");
  ASSERT_GE(head, 0);
  EXPECT_EQ(s.parents[head], neck);
  EXPECT_EQ(s.parents[reye], head);
  EXPECT_EQ(s.parents[s.find("rForeArm")], s.find("rShldr"));
  EXPECT_EQ(s.parents[s.find("rCollar")], s.find("chest"));
  // "JOINT head ... OFFSET -0.24384 7.07133 1.2192".
  EXPECT_FLOAT_EQ(s.offsets[head].x, -0.24384f);
  EXPECT_FLOAT_EQ(s.offsets[head].y, 7.07133f);
  EXPECT_FLOAT_EQ(s.offsets[head].z, 1.2192f);
  // The first End Site is leftEye's: "OFFSET 1 0 0".
  EXPECT_EQ(s.end_sites[0].parent, s.find("leftEye"));
  EXPECT_EQ(s.end_sites[0].offset, glm::vec3(1, 0, 0));
  // Root: "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation".
  ASSERT_EQ(f.channels[0].size(), 6u);
  EXPECT_EQ(f.channels[0][3], BvhChannel::Zrotation);
  EXPECT_EQ(f.channels[0][4], BvhChannel::Yrotation);
  EXPECT_EQ(f.channels[0][5], BvhChannel::Xrotation);
  EXPECT_EQ(f.channels[1].size(), 3u);
  EXPECT_EQ(f.motion.animated_translation[0], 1);
  EXPECT_EQ(f.motion.animated_translation[1], 0);
}

TEST(BvhPirouette, ChannelValuesAsPrinted) {
  const BvhFile f = read_ok("pirouette.bvh");
  const Motion& m = f.motion;
  // First values of the first and last frame lines, as printed in the file.
  EXPECT_FLOAT_EQ(m.frame_translations(0)[0].x, 15.3137f);
  EXPECT_FLOAT_EQ(m.frame_translations(0)[0].y, 84.8855f);
  EXPECT_FLOAT_EQ(m.frame_translations(0)[0].z, 152.037f);
  EXPECT_FLOAT_EQ(m.frame_translations(591)[0].x, -22.259f);
  EXPECT_FLOAT_EQ(m.frame_translations(591)[0].y, 71.4852f);
  EXPECT_FLOAT_EQ(m.frame_translations(591)[0].z, 127.337f);
  // Joints without position channels keep their offset.
  EXPECT_EQ(m.frame_translations(591)[1], m.skeleton.offsets[1]);
  // Frame 0, root rotation "0.0 0.0 0.0": identity.
  expect_same_rotation(m.frame_rotations(0)[0], glm::quat(1, 0, 0, 0), kQuatFloat, "hip frame 0");
}

TEST(BvhPirouette, QuaternionsMatchAnIndependentOracle) {
  const BvhFile f = read_ok("pirouette.bvh");
  const Motion& m = f.motion;
  // Oracle: numpy 1.26.4 (build/pyenv), rotation matrices R(axis, deg) multiplied in channel order
  // and converted with Shepperd's method; values w, x, y, z from the frame lines of the file:
  //   hip 591 (Z Y X = 180.965 -18.7087 573.482):  0.1532519  0.0547742 -0.9444544  0.2855161
  //   abdomen 591 (Z X Y = -14.7504 2.35984 12.7464): 0.9856823 0.0345416 0.1074354 -0.1252791
  //   hip 300 (Z Y X = 311.036 -79.4252 426.664): 0.7304247  0.1634715 -0.6610061  0.0531769
  expect_same_rotation(m.frame_rotations(591)[0], glm::quat(0.1532519f, 0.0547742f, -0.9444544f, 0.2855161f),
                       kQuatFloat, "hip 591");
  expect_same_rotation(m.frame_rotations(591)[1], glm::quat(0.9856823f, 0.0345416f, 0.1074354f, -0.1252791f),
                       kQuatFloat, "abdomen 591");
  expect_same_rotation(m.frame_rotations(300)[0], glm::quat(0.7304247f, 0.1634715f, -0.6610061f, 0.0531769f),
                       kQuatFloat, "hip 300");
  // And the same through glm::rotate matrices.
  expect_same_rotation(m.frame_rotations(591)[1], matrix_quat("ZXY", -14.7504, 2.35984, 12.7464), kQuatFloat,
                       "abdomen 591 (glm)");
}

// --- Hand-made edge cases ---------------------------------------------------------------------

TEST(BvhEdge, EveryRotationOrderMatchesMatrices) {
  const BvhFile f = read_ok("orders.bvh");
  const Motion& m = f.motion;
  ASSERT_EQ(m.joint_count(), 6u);
  ASSERT_EQ(m.frame_count, 2u);
  const char* orders[6] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  const double v[18] = {10, 20, 30, -40, 50, -60, 70, -80, 15, 25, 35, 45, -100, 110, -120, 5, -89, 170};
  for (int j = 0; j < 6; ++j) {
    expect_same_rotation(m.frame_rotations(0)[j],
                         matrix_quat(orders[j], v[3 * j], v[3 * j + 1], v[3 * j + 2]), kQuatFloat, orders[j]);
    expect_same_rotation(m.frame_rotations(1)[j], glm::quat(1, 0, 0, 0), kQuatFloat, orders[j]);
  }
}

TEST(BvhEdge, CrlfLineEnds) {
  const BvhFile f = read_ok("crlf.bvh");
  const Motion& m = f.motion;
  ASSERT_EQ(m.joint_count(), 1u);
  EXPECT_EQ(m.skeleton.names[0], "Hips");  // no '\r' kept in the name
  ASSERT_EQ(m.frame_count, 2u);
  EXPECT_NEAR(m.frame_time, 0.033333, 1e-9);
  EXPECT_EQ(m.frame_translations(1)[0], glm::vec3(-1, -2, -3));
  expect_same_rotation(m.frame_rotations(0)[0], matrix_quat("ZXY", 10, 20, 30), kQuatFloat, "crlf");
  EXPECT_EQ(m.skeleton.end_sites[0].offset, glm::vec3(0, 5, 0));
}

TEST(BvhEdge, TabsBlanksAndBlankLines) {
  const BvhFile f = read_ok("tabs.bvh");
  const Motion& m = f.motion;
  ASSERT_EQ(m.joint_count(), 2u);
  EXPECT_EQ(m.skeleton.names[1], "Spine");
  ASSERT_EQ(m.frame_count, 3u);
  EXPECT_NEAR(m.frame_time, 0.0083333, 1e-12);
  EXPECT_EQ(m.frame_translations(2)[0], glm::vec3(100, 200, 300));
  expect_same_rotation(m.frame_rotations(1)[1], matrix_quat("ZXY", 70, 80, 90), kQuatFloat, "tabs");
}

TEST(BvhEdge, ChannelSubsetsAndPositionsOnAnyJoint) {
  const BvhFile f = read_ok("channels.bvh");
  const Motion& m = f.motion;
  ASSERT_EQ(m.joint_count(), 5u);
  ASSERT_EQ(m.frame_count, 2u);
  EXPECT_EQ(f.channels[1].size(), 0u);  // "CHANNELS 0"
  EXPECT_EQ(f.channels[4].size(), 0u);  // no CHANNELS line at all
  const std::vector<std::uint8_t> animated = {1, 0, 0, 1, 0};
  EXPECT_EQ(m.animated_translation, animated);
  // Root: positions only, rotation identity.
  EXPECT_EQ(m.frame_translations(0)[0], glm::vec3(0.5f, 1.5f, 2.5f));
  expect_same_rotation(m.frame_rotations(0)[0], glm::quat(1, 0, 0, 0), kQuatFloat, "root");
  // "still": no channels, offset kept.
  EXPECT_EQ(m.frame_translations(1)[1], glm::vec3(1, 2, 3));
  // "turn": only Yrotation (30, then -90).
  expect_same_rotation(m.frame_rotations(0)[2], matrix_quat("YXZ", 30, 0, 0), kQuatFloat, "turn");
  expect_same_rotation(m.frame_rotations(1)[2], matrix_quat("YXZ", -90, 0, 0), kQuatFloat, "turn");
  // "slider": Zrotation then positions, which replace the offset 7 8 9.
  expect_same_rotation(m.frame_rotations(0)[3], matrix_quat("ZXY", 45, 0, 0), kQuatFloat, "slider");
  expect_same_rotation(m.frame_rotations(1)[3], glm::quat(1, 0, 0, 0), kQuatFloat, "slider");
  EXPECT_EQ(m.frame_translations(0)[3], glm::vec3(-1, -2, -3));
  EXPECT_EQ(m.frame_translations(1)[3], glm::vec3(10, 20, 30));
  EXPECT_EQ(m.frame_translations(1)[4], glm::vec3(0, 0, 1));
}

TEST(BvhEdge, FewerFramesThanAnnounced) {
  const BvhFile f = read_ok("truncated.bvh", {.allow_truncated = true});
  EXPECT_TRUE(f.truncated);
  EXPECT_EQ(f.frames_announced, 5u);
  EXPECT_EQ(f.motion.frame_count, 2u);  // "7 8" has no newline and too few values: dropped
  EXPECT_EQ(f.motion.rotations.size(), 2u);
  const Error e = read_err("truncated.bvh", {.allow_truncated = false});
  EXPECT_EQ(e.code, ErrorCode::truncated);
  EXPECT_EQ(e.where, "truncated.bvh:16:4");
}

TEST(BvhEdge, HugeAnnouncedFrameCountDoesNotAllocate) {
  const BvhFile f = read_ok("huge_frames.bvh");
  EXPECT_EQ(f.frames_announced, 4000000000u);
  EXPECT_EQ(f.motion.frame_count, 0u);
  EXPECT_TRUE(f.truncated);
  EXPECT_LT(f.motion.rotations.capacity(), 16u);
  EXPECT_EQ(read_err("huge_frames.bvh", {.allow_truncated = false}).code, ErrorCode::truncated);
}

TEST(BvhEdge, MissingBrace) {
  const Error e = read_err("missing_brace.bvh");
  EXPECT_EQ(e.code, ErrorCode::syntax);
  EXPECT_EQ(e.where, "missing_brace.bvh:7:5");
  EXPECT_NE(e.message.find("expected '{' after joint name, found 'OFFSET'"), std::string::npos) << e.message;
}

TEST(BvhEdge, BadNumber) {
  const Error e = read_err("bad_number.bvh");
  EXPECT_EQ(e.code, ErrorCode::syntax);
  EXPECT_EQ(e.where, "bad_number.bvh:11:3");
  EXPECT_NE(e.message.find("'5x'"), std::string::npos) << e.message;
}

TEST(BvhEdge, TooFewValues) {
  const Error e = read_err("too_few_values.bvh");
  EXPECT_EQ(e.code, ErrorCode::syntax);
  EXPECT_EQ(e.where, "too_few_values.bvh:11:4");
}

TEST(BvhEdge, TooManyValues) {
  const Error e = read_err("too_many_values.bvh");
  EXPECT_EQ(e.code, ErrorCode::syntax);
  EXPECT_EQ(e.where, "too_many_values.bvh:11:7");
  EXPECT_NE(e.message.find("'7'"), std::string::npos) << e.message;
}

std::string small_file(std::string_view frames_and_body) {
  return std::string("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n") +
         std::string(frames_and_body);
}

TEST(BvhEdge, ValueErrors) {
  const std::string tail = "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n";
  auto code_of = [](const std::string& text) {
    auto r = read_bvh(text, "t");
    return r ? std::optional<ErrorCode>{} : std::optional<ErrorCode>{r.error().code};
  };
  EXPECT_EQ(code_of(small_file(tail + "1 nan 2\n")), ErrorCode::bad_value);
  EXPECT_EQ(code_of(small_file(tail + "1 inf 2\n")), ErrorCode::bad_value);
  EXPECT_EQ(code_of(small_file(tail + "1 1e999 2\n")), ErrorCode::bad_value);
  EXPECT_EQ(code_of(small_file(tail + "1 1e300 2\n")), ErrorCode::bad_value);  // beyond float
  EXPECT_EQ(code_of(small_file("}\nMOTION\nFrames: 99999999999\nFrame Time: 0.01\n")), ErrorCode::bad_value);
  EXPECT_EQ(code_of(small_file("}\nMOTION\nFrames: 1\nFrame Time: -0.01\n0 0 0\n")), ErrorCode::bad_value);
  EXPECT_EQ(code_of(small_file("  JOINT a\n  {\n    OFFSET 0 0 0\n  }\n" + tail + "0 0 0\n")),
            ErrorCode::bad_value);                                                       // duplicate name
  EXPECT_EQ(code_of(small_file("  CHANNELS 1 Xrotation\n" + tail)), ErrorCode::syntax);  // two CHANNELS
  EXPECT_EQ(code_of(small_file(tail + "1 2 3\n4 5 6\n")), ErrorCode::syntax);  // more lines than Frames
  EXPECT_EQ(code_of(""), ErrorCode::truncated);
  EXPECT_EQ(code_of("HIERARCHY\nROOT a\n{\n  OFFSET 0 0"), ErrorCode::truncated);
  // Nesting deeper than the limit.
  std::string deep = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n";
  for (int i = 1; i < 400; ++i) deep += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 0 0\n";
  EXPECT_EQ(code_of(deep), ErrorCode::unsupported);
  // Varied "Frame Time:" spellings.
  for (const char* ft : {"Frame Time:0.01", "Frame  Time: 0.01", "Frame\tTime :\t0.01", "frame time: 0.01"}) {
    auto r = read_bvh(small_file("}\nMOTION\nFrames: 1\n" + std::string(ft) + "\n0 0 0\n"), "t");
    EXPECT_TRUE(r.has_value()) << ft;
  }
}

// --- Writer ----------------------------------------------------------------------------------

TEST(BvhWrite, RoundTripPirouette) {
  const BvhFile a = read_ok("pirouette.bvh");
  std::ostringstream out;
  write_bvh(a.motion, out);
  const std::string text = out.str();
  EXPECT_TRUE(text.starts_with("HIERARCHY\nROOT hip\n{\n  OFFSET 0 0 0\n"));
  EXPECT_NE(text.find("\nFrames: 592\nFrame Time: 0.00833333\n"), std::string::npos);
  auto b = read_bvh(text, "written");
  ASSERT_TRUE(b.has_value()) << b.error().to_string();
  const Motion& ma = a.motion;
  const Motion& mb = b->motion;
  EXPECT_TRUE(ma.skeleton.same_hierarchy(mb.skeleton, 0.0f));
  EXPECT_EQ(mb.frame_count, ma.frame_count);
  EXPECT_EQ(mb.frame_time, ma.frame_time);
  EXPECT_EQ(mb.animated_translation, ma.animated_translation);
  ASSERT_EQ(mb.rotations.size(), ma.rotations.size());
  // Angles printed with 6 decimals: the rotation differs by at most ~1e-6 degrees per axis.
  const float max_angle = glm::radians(kBvhTextDegrees);
  for (std::size_t i = 0; i < ma.rotations.size(); ++i) {
    const float d = std::fabs(glm::dot(ma.rotations[i], mb.rotations[i]));
    ASSERT_GE(d, std::cos(max_angle / 2.0f) - 1e-6f) << "sample " << i;
    ASSERT_EQ(ma.translations[i], mb.translations[i]) << "sample " << i;
  }
  // A second round trip stays within the same tolerance of the original.
  std::ostringstream out2;
  write_bvh(mb, out2);
  auto c = read_bvh(out2.str(), "written twice");
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  for (std::size_t i = 0; i < ma.rotations.size(); ++i)
    ASSERT_GE(std::fabs(glm::dot(ma.rotations[i], c->motion.rotations[i])), std::cos(max_angle) - 1e-6f);
}

TEST(BvhWrite, GimbalLockAndEndSites) {
  Motion m;
  m.skeleton.names = {"root", "arm"};
  m.skeleton.parents = {kNoParent, 0};
  m.skeleton.offsets = {glm::vec3(0), glm::vec3(0, 1.5f, 0)};
  m.skeleton.parts = {BodyPart::LowerBody, BodyPart::LowerBody};
  m.skeleton.end_sites = {{1, glm::vec3(0, 0, 2)}};
  m.frame_time = 0.01;
  m.frame_count = 2;
  m.animated_translation = {1, 0};
  m.rotations = {matrix_quat("ZXY", 30, 90, 40), matrix_quat("ZXY", 10, -90, -20),
                 matrix_quat("XYZ", 1, 2, 3), glm::quat(1, 0, 0, 0)};
  m.translations = {glm::vec3(1, 2, 3), glm::vec3(0, 1.5f, 0), glm::vec3(-4, 5, 6), glm::vec3(0, 1.5f, 0)};
  std::ostringstream out;
  write_bvh(m, out);
  EXPECT_NE(out.str().find("Frame Time: 0.010000\n"), std::string::npos) << out.str();
  auto b = read_bvh(out.str(), "written");
  ASSERT_TRUE(b.has_value()) << b.error().to_string();
  EXPECT_TRUE(m.skeleton.same_hierarchy(b->motion.skeleton, 0.0f));
  EXPECT_EQ(b->motion.skeleton.end_sites[0].offset, glm::vec3(0, 0, 2));
  for (std::size_t i = 0; i < m.rotations.size(); ++i)
    expect_same_rotation(b->motion.rotations[i], m.rotations[i], 1e-5f, "sample " + std::to_string(i));
  EXPECT_EQ(b->motion.translations, m.translations);
}

// --- Robustness ------------------------------------------------------------------------------

TEST(BvhRobustness, PrefixesAndMutationsNeverCrash) {
  const std::string base = slurp("channels.bvh");
  ASSERT_FALSE(base.empty());
  int ok = 0;
  for (std::size_t n = 0; n <= base.size(); ++n) {
    auto r = read_bvh(std::string_view(base).substr(0, n), "prefix");
    if (r) {
      ++ok;
      EXPECT_EQ(r->motion.rotations.size(), std::size_t{r->motion.frame_count} * r->motion.joint_count());
    }
  }
  EXPECT_GT(ok, 0);
  std::mt19937 rng(12345);
  const std::string tabs = slurp("tabs.bvh");
  for (int i = 0; i < 4000; ++i) {
    std::string s = (i % 2 == 0) ? base : tabs;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) s[rng() % s.size()] = static_cast<char>(rng() & 0xff);
    auto r = read_bvh(s, "mutant", {.allow_truncated = (i % 3) != 0});
    if (r) {
      EXPECT_TRUE(r->motion.skeleton.is_valid());
      EXPECT_EQ(r->motion.translations.size(), std::size_t{r->motion.frame_count} * r->motion.joint_count());
      for (const glm::quat& q : r->motion.rotations) ASSERT_TRUE(std::isfinite(q.w) && std::isfinite(q.x));
    }
  }
}

}  // namespace
}  // namespace signcom::import
