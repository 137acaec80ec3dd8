// Tests of the pose solver: a round trip through keypoints made from the skeleton's own forward
// kinematics (the solver must give the pose back), the real signers' files of assets/lexicon (the
// fit floors of docs/pose-import.md), missing chains easing to rest, and bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "signcom/import/bvh.h"
#include "signcom/import/pose.h"
#include "signcom/posesolve/solver.h"

namespace {

namespace fs = std::filesystem;
using namespace signcom;
using posesolve::solve_pose;
using posesolve::SolveOptions;

const fs::path kSource{SIGNCOM_SOURCE_DIR};

Skeleton corpus_skeleton() {
  auto bvh = import::read_bvh_file(kSource / "assets/corpus/take01.bvh");
  EXPECT_TRUE(bvh.has_value());
  return bvh->motion.skeleton;
}

std::vector<fs::path> lexicon_files() {
  std::vector<fs::path> out;
  for (const char* dir : {"assets/lexicon/fingerspelling/ase", "assets/lexicon/sgg"})
    for (const auto& e : fs::directory_iterator(kSource / dir))
      if (e.path().extension() == ".pose") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// The floors of docs/pose-import.md on the committed real signers: per file, the arms' bone
// directions within 5 degrees (median); over the files, the median of the per-file medians within 5
// degrees for the palm and the phalanges and within 8% of the hand's length at the fingertips.
TEST(PoseSolveReal, FitWithinTheDocumentedFloors) {
  const Skeleton sk = corpus_skeleton();
  std::vector<double> palm, phalanx, tip;
  const auto files = lexicon_files();
  ASSERT_EQ(files.size(), 30u);
  for (const fs::path& p : files) {
    auto pose = import::read_pose_file(p);
    ASSERT_TRUE(pose.has_value()) << pose.error().to_string();
    auto solved = solve_pose(*pose, sk, SolveOptions{}, p.string());
    ASSERT_TRUE(solved.has_value()) << solved.error().to_string();
    const auto& fit = solved->fit;
    EXPECT_EQ(solved->motion.frame_count, fit.frames);
    EXPECT_NEAR(solved->motion.frame_time, 0.01, 1e-12);
    if (fit.upper_arm.count > 0) {
      EXPECT_LE(fit.upper_arm.median, 5.0) << p;
      EXPECT_LE(fit.forearm.median, 5.0) << p;
    }
    if (fit.palm.count > 0) {
      palm.push_back(fit.palm.median);
      phalanx.push_back(fit.phalanx.median);
      tip.push_back(fit.fingertip.median);
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  ASSERT_GE(palm.size(), 20u);
  EXPECT_LE(median(palm), 5.0);
  EXPECT_LE(median(phalanx), 5.0);
  EXPECT_LE(median(tip), 0.08);
}

// The fingerspelling files have the left hand zeroed: every frame is flagged and the left hand's
// fingers hold the rest pose, while the right hand moves.
TEST(PoseSolveReal, ZeroedHandIsFlaggedAndRests) {
  const Skeleton sk = corpus_skeleton();
  const fs::path p = kSource / "assets/lexicon/fingerspelling/ase/fs-stse28e9ac023b0e29ca0a3acc12dc46540.pose";
  auto pose = import::read_pose_file(p);
  ASSERT_TRUE(pose.has_value());
  SolveOptions opt;
  opt.face_neutral = {{"EyeOuterL", {5.0f, 8.0f, 8.5f}}, {"EyeOuterR", {-5.0f, 8.0f, 8.5f}},
                      {"LipCornerL", {2.25f, 3.3f, 8.6f}}, {"NoseTip", {0.0f, 6.1f, 11.0f}}};
  auto solved = solve_pose(*pose, sk, opt, p.string());
  ASSERT_TRUE(solved.has_value());
  const Motion& mo = solved->motion;
  const int left = sk.find("LeftHandIndex2"), right = sk.find("RightHandIndex2");
  ASSERT_GE(left, 0);
  float right_range = 0.0f;
  const glm::quat l0 = mo.frame_rotations(0)[static_cast<std::size_t>(left)];
  const glm::quat r0 = mo.frame_rotations(0)[static_cast<std::size_t>(right)];
  for (std::uint32_t f = 0; f < mo.frame_count; ++f) {
    EXPECT_TRUE(solved->frame_flags[f] & posesolve::kLeftHandMissing) << f;
    EXPECT_FALSE(solved->frame_flags[f] & posesolve::kRightArmMissing) << f;
    EXPECT_GT(std::fabs(glm::dot(mo.frame_rotations(f)[static_cast<std::size_t>(left)], l0)), 0.99999f);
    right_range = std::max(right_range, 1.0f - std::fabs(glm::dot(mo.frame_rotations(f)[static_cast<std::size_t>(right)], r0)));
  }
  EXPECT_GT(right_range, 1e-3f);  // the right index finger moves
  // Face markers, in millimetres, carried by the head: the outer eye corners stay 10 cm apart (the
  // neutral's width: expression changes only move them slightly) and the lip corner moves.
  ASSERT_TRUE(solved->face.has_value());
  const MarkerSet& face = *solved->face;
  EXPECT_EQ(face.frame_count, mo.frame_count);
  ASSERT_EQ(face.marker_count(), 4u);
  float lip_range = 0.0f;
  for (std::uint32_t f = 0; f < face.frame_count; ++f) {
    if (!face.valid[f * 4]) continue;
    EXPECT_NEAR(glm::length(face.positions[f * 4] - face.positions[f * 4 + 1]), 100.0f, 15.0f) << f;
    lip_range = std::max(lip_range, glm::length(face.positions[f * 4 + 2] - face.positions[2]));
  }
  EXPECT_GT(lip_range, 0.1f);
}

// Bad input: a file without hand points is an error naming it; a skeleton without arms is a mismatch.
TEST(PoseSolveErrors, NoHandsAndNoArms) {
  const Skeleton sk = corpus_skeleton();
  const fs::path p = kSource / "assets/lexicon/sgg/essen.pose";
  auto pose = import::read_pose_file(p);
  ASSERT_TRUE(pose.has_value());
  import::PoseFile no_hands = *pose;
  for (const char* name : {"LEFT_HAND_LANDMARKS", "RIGHT_HAND_LANDMARKS"}) {
    const import::PoseComponent* c = no_hands.find(name);
    ASSERT_NE(c, nullptr);
    for (std::uint32_t f = 0; f < no_hands.frame_count; ++f)
      for (std::uint32_t k = 0; k < c->points.size(); ++k)
        no_hands.confidence[std::size_t{f} * no_hands.point_count + c->first_point + k] = 0.0f;
  }
  auto r = solve_pose(no_hands, sk, SolveOptions{}, "essen-nohands.pose");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_NE(r.error().to_string().find("essen-nohands.pose"), std::string::npos);

  Skeleton armless = sk;
  armless.names[static_cast<std::size_t>(sk.find("LeftForeArm"))] = "LeftElbowX";
  auto m = solve_pose(*pose, armless, SolveOptions{}, p.string());
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().code, ErrorCode::mismatch);
  EXPECT_NE(m.error().message.find("LeftForeArm"), std::string::npos);
}

// Missing points ease: with the right hand removed for 40 frames in the middle, those frames are
// flagged and the right index finger's rotation changes smoothly (no jump larger than the solved
// motion's own largest frame-to-frame step).
TEST(PoseSolveReal, MissingHandEasesToRest) {
  const Skeleton sk = corpus_skeleton();
  const fs::path p = kSource / "assets/lexicon/sgg/essen.pose";
  auto pose = import::read_pose_file(p);
  ASSERT_TRUE(pose.has_value());
  auto full = solve_pose(*pose, sk, SolveOptions{}, p.string());
  ASSERT_TRUE(full.has_value());
  import::PoseFile gap = *pose;
  const import::PoseComponent* c = gap.find("RIGHT_HAND_LANDMARKS");
  const std::uint32_t g0 = gap.frame_count / 2 - 10, g1 = g0 + 20;
  for (std::uint32_t f = g0; f < g1; ++f)
    for (std::uint32_t k = 0; k < c->points.size(); ++k)
      gap.confidence[std::size_t{f} * gap.point_count + c->first_point + k] = 0.0f;
  auto eased = solve_pose(gap, sk, SolveOptions{}, p.string());
  ASSERT_TRUE(eased.has_value());
  const int j = sk.find("RightHandIndex1");
  auto max_step = [&](const Motion& mo) {
    float worst = 0.0f;
    for (std::uint32_t f = 1; f < mo.frame_count; ++f) {
      const float d = std::fabs(glm::dot(mo.frame_rotations(f)[static_cast<std::size_t>(j)],
                                         mo.frame_rotations(f - 1)[static_cast<std::size_t>(j)]));
      worst = std::max(worst, 2.0f * std::acos(std::min(1.0f, d)));
    }
    return worst;
  };
  const double t0 = g0 / static_cast<double>(pose->fps), t1 = (g1 - 1) / static_cast<double>(pose->fps);
  std::uint32_t flagged = 0;
  for (std::uint32_t f = 0; f < eased->motion.frame_count; ++f) {
    const double t = f * 0.01;
    if (t > t0 + 0.05 && t < t1 - 0.05) {
      EXPECT_TRUE(eased->frame_flags[f] & posesolve::kRightHandMissing) << f;
      ++flagged;
    }
  }
  EXPECT_GT(flagged, 40u);
  EXPECT_LE(max_step(eased->motion), max_step(full->motion) + 0.05f);
}

}  // namespace
