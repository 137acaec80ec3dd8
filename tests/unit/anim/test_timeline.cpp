// The Timeline: playback styles frame for frame, fades, priorities, nested blenders, underruns, IK
// and markers, against hand-computed poses over ramp motions (frame f = base + f degrees about Z).

#include <vector>

#include <gtest/gtest.h>

#include "anim_fixtures.h"
#include "signcom/anim/local_to_model_job.h"
#include "signcom/anim/memory_motion_source.h"
#include "signcom/anim/timeline.h"
#include "signcom/synth/skeleton.h"
#include "tolerances.h"

namespace signcom::anim {
namespace {

using signcom::test::kAnimAngleDeg;
using signcom::test::kIkReachCm;
using test::angle_between;
using test::rot_z;

struct Rig {
  explicit Rig(Skeleton s = test::tiny_skeleton()) : skeleton(s), timeline(s) {
    rot.resize(s.joint_count());
    trans.resize(s.joint_count());
    timeline.set_source(&source);
  }
  FrameInfo at(double t) { return timeline.evaluate(t, PoseView{rot, trans}); }
  ControllerId play(std::uint32_t seq, PartMask parts, double start, PlayStyle style = PlayStyle::once,
                    BlenderId parent = Timeline::kRoot, double fade_in = 0.0, double fade_out = 0.0) {
    ControllerSpec c;
    c.parts = parts;
    c.start = start;
    c.fade_in = fade_in;
    c.fade_out = fade_out;
    c.curve = FadeCurve::linear;
    PlaybackParams p;
    p.motion = {seq, 0, source.frame_count(seq), 100.0, parts};
    p.style = style;
    c.params = p;
    auto id = timeline.add_controller(parent, c);
    EXPECT_TRUE(id.has_value());
    return id.value_or(0);
  }
  Skeleton skeleton;
  MemoryMotionSource source;
  Timeline timeline;
  std::vector<glm::quat> rot;
  std::vector<glm::vec3> trans;
};

constexpr PartMask kArm = part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers);

TEST(Timeline, OncePlaysFramesThenHoldsAndEnds) {
  Rig r;
  const auto seq = r.source.add(test::ramp_motion(r.skeleton, 50, 0.0f));
  r.play(seq, kAllPartsMask & ~part_bit(BodyPart::Face), 1.0);
  EXPECT_NEAR(r.timeline.controller(0).end, 1.49, 1e-9);
  for (int k = 0; k < 50; k += 7) {
    r.at(1.0 + k * 0.01);
    EXPECT_LT(angle_between(r.rot[2], rot_z(static_cast<float>(k))), kAnimAngleDeg) << k;
    EXPECT_NEAR(r.trans[0].x, static_cast<float>(k), 1e-3f);
  }
  r.at(0.5);  // before: the rest pose
  EXPECT_LT(angle_between(r.rot[2], glm::quat(1, 0, 0, 0)), kAnimAngleDeg);
  r.at(2.0);  // after its end
  EXPECT_LT(angle_between(r.rot[2], glm::quat(1, 0, 0, 0)), kAnimAngleDeg);
}

TEST(Timeline, ReversePlaysFrameForFrameBackwards) {
  Rig r;
  const auto seq = r.source.add(test::ramp_motion(r.skeleton, 30, 5.0f));
  r.play(seq, kArm, 0.0, PlayStyle::reverse);
  for (int k = 0; k < 30; ++k) {
    r.at(k * 0.01);
    const Motion& m = r.source.motion(seq);
    const auto src = m.frame_rotations(static_cast<std::uint32_t>(29 - k));
    EXPECT_LT(angle_between(r.rot[2], src[2]), kAnimAngleDeg) << k;
    EXPECT_LT(angle_between(r.rot[3], src[3]), kAnimAngleDeg) << k;
  }
}

TEST(Timeline, RepeatWraps) {
  Rig r;
  const auto seq = r.source.add(test::ramp_motion(r.skeleton, 10, 0.0f));
  ControllerSpec c;
  c.parts = kArm;
  PlaybackParams p;
  p.motion = {seq, 0, 10, 100.0, kArm};
  p.style = PlayStyle::repeat;
  p.repeat_count = 3;
  c.params = p;
  ASSERT_TRUE(r.timeline.add_controller(Timeline::kRoot, c));
  EXPECT_NEAR(r.timeline.controller(0).end, 0.3, 1e-9);
  r.at(0.13);
  EXPECT_LT(angle_between(r.rot[2], rot_z(3)), kAnimAngleDeg);
}

TEST(Timeline, FadeInBlendsFromRestPose) {
  Rig r;
  const auto seq = r.source.add(test::ramp_motion(r.skeleton, 100, 40.0f));
  r.play(seq, kArm, 0.0, PlayStyle::once, Timeline::kRoot, 0.2, 0.2);
  // t = 0.1: frame 10 (50 deg), fade 0.5 linear: slerp(rest 0, 50, 0.5) = 25 deg.
  r.at(0.1);
  EXPECT_LT(angle_between(r.rot[2], rot_z(25)), kAnimAngleDeg);
  // t = 0.94: frame 94 (134 deg), fade out (0.99 - 0.94) / 0.2 = 0.25: 33.5 deg.
  r.at(0.94);
  EXPECT_LT(angle_between(r.rot[2], rot_z(33.5f)), 2e-3f);
  // The spine is not in the mask: rest pose throughout.
  EXPECT_LT(angle_between(r.rot[1], glm::quat(1, 0, 0, 0)), kAnimAngleDeg);
}

TEST(Timeline, SmallerSubSkeletonHasPriority) {
  Rig r;
  const auto a = r.source.add(test::ramp_motion(r.skeleton, 100, 10.0f));
  const auto b = r.source.add(test::ramp_motion(r.skeleton, 100, 70.0f));
  r.play(b, part_bit(BodyPart::RightFingers), 0.0, PlayStyle::once, Timeline::kRoot, 0.0, 0.0);
  r.play(a, kUpperBodyMask, 0.0);  // added later and bigger: lower priority
  r.at(0.0);
  EXPECT_LT(angle_between(r.rot[3], rot_z(70)), kAnimAngleDeg);  // fingers from b
  EXPECT_LT(angle_between(r.rot[2], rot_z(10)), kAnimAngleDeg);  // arm from a
  EXPECT_LT(angle_between(r.rot[1], rot_z(10)), kAnimAngleDeg);
}

TEST(Timeline, LaterStartCrossfadesOverEarlierAtEqualPriority) {
  Rig r;
  const auto a = r.source.add(test::ramp_motion(r.skeleton, 200, 0.0f));
  const auto b = r.source.add(test::ramp_motion(r.skeleton, 200, 100.0f));
  r.play(a, kArm, 0.0);
  r.play(b, kArm, 0.5, PlayStyle::once, Timeline::kRoot, 0.2, 0.0);
  // t = 0.6: a at frame 60 (60 deg), b at frame 10 (110 deg) with fade 0.5: takes 0.5, a gets the
  // remaining 0.5: 85 deg.
  r.at(0.6);
  EXPECT_LT(angle_between(r.rot[2], rot_z(85)), kAnimAngleDeg);
}

TEST(Timeline, NestedBlenderEntersParentAsOneLayer) {
  Rig r;
  const auto a = r.source.add(test::ramp_motion(r.skeleton, 100, 0.0f));
  const auto b = r.source.add(test::ramp_motion(r.skeleton, 100, 90.0f));
  auto hands = r.timeline.add_blender(Timeline::kRoot, {"hands", 10, 0.5f});
  ASSERT_TRUE(hands);
  r.play(b, kArm, 0.0, PlayStyle::once, *hands);
  r.play(a, kArm, 0.0);
  // The blender covers the arm fully (accumulated 1) x weight 0.5 = 0.5 at 90 deg; a takes the other
  // 0.5 at 0 deg: 45 deg.
  r.at(0.0);
  EXPECT_LT(angle_between(r.rot[2], rot_z(45)), kAnimAngleDeg);
  EXPECT_EQ(r.timeline.blender(*hands).label, "hands");
  EXPECT_FALSE(r.timeline.add_blender(99, {}));
}

TEST(Timeline, PerJointWeightsScaleTheMask) {
  Rig r;
  const auto a = r.source.add(test::ramp_motion(r.skeleton, 10, 60.0f));
  ControllerSpec c;
  c.parts = kArm;
  c.joint_weights = {{3, 0.5f}, {1, 1.0f}};  // joint 1 is outside the mask: ignored
  PlaybackParams p;
  p.motion = {a, 0, 10, 100.0, kArm};
  c.params = p;
  ASSERT_TRUE(r.timeline.add_controller(Timeline::kRoot, c));
  r.at(0.0);
  EXPECT_LT(angle_between(r.rot[3], rot_z(30)), kAnimAngleDeg);
  EXPECT_LT(angle_between(r.rot[2], rot_z(60)), kAnimAngleDeg);
  EXPECT_LT(angle_between(r.rot[1], glm::quat(1, 0, 0, 0)), kAnimAngleDeg);
}

TEST(Timeline, UnderrunHoldsLastGoodPoseAndCounts) {
  Rig r;
  const auto a = r.source.add(test::ramp_motion(r.skeleton, 100, 0.0f));
  r.play(a, kArm, 0.0);
  r.at(0.2);
  r.source.set_unavailable(a, true);
  const FrameInfo info = r.at(0.3);
  EXPECT_EQ(info.underruns, 1u);
  EXPECT_LT(angle_between(r.rot[2], rot_z(20)), kAnimAngleDeg);  // held
  r.at(0.4);
  EXPECT_EQ(r.timeline.underrun_count(), 2u);
  r.source.set_unavailable(a, false);
  r.at(0.5);
  EXPECT_LT(angle_between(r.rot[2], rot_z(50)), kAnimAngleDeg);
  EXPECT_GT(r.source.prefetch_calls(), 0u);
}

TEST(Timeline, NeverSampledControllerTakesNoWeight) {
  Rig r;
  const auto a = r.source.add(test::ramp_motion(r.skeleton, 100, 30.0f));
  r.play(a, kArm, 0.0);
  r.source.set_unavailable(a, true);
  EXPECT_EQ(r.at(0.1).underruns, 1u);
  EXPECT_LT(angle_between(r.rot[2], glm::quat(1, 0, 0, 0)), kAnimAngleDeg);
}

TEST(Timeline, KeyframeControllerDrivesOnlyKeyedJoints) {
  Rig r;
  ControllerSpec c;
  c.parts = kArm;
  KeyframeParams k;
  k.keys = {{0.0, {{2, rot_z(0)}}}, {1.0, {{2, rot_z(80)}}}};
  c.params = k;
  ASSERT_TRUE(r.timeline.add_controller(Timeline::kRoot, c));
  EXPECT_DOUBLE_EQ(r.timeline.controller(0).end, 1.0);
  r.at(0.25);
  EXPECT_LT(angle_between(r.rot[2], rot_z(20)), kAnimAngleDeg);
  ControllerSpec bad = c;
  std::get<KeyframeParams>(bad.params).keys[1].time = 0.0;
  EXPECT_EQ(r.timeline.add_controller(Timeline::kRoot, bad).error().code, ErrorCode::bad_value);
}

TEST(Timeline, RejectsBadSpecs) {
  Rig r;
  ControllerSpec c;
  c.label = "X#0";
  c.parts = 0;
  auto e = r.timeline.add_controller(Timeline::kRoot, c);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().where, "X#0");
  c.parts = kArm;
  PlaybackParams p;
  p.motion = {0, 5, 5, 100.0, kArm};
  c.params = p;
  EXPECT_EQ(r.timeline.add_controller(Timeline::kRoot, c).error().code, ErrorCode::bad_value);
  c.params = IkParams{};
  EXPECT_EQ(r.timeline.add_controller(Timeline::kRoot, c).error().code, ErrorCode::not_found);  // no arm chain
}

TEST(Timeline, IkReachesTargetOverRecordedArm) {
  const Skeleton s = synth::make_signer_skeleton();
  Rig r(s);
  ControllerSpec c;
  c.parts = part_bit(BodyPart::RightUpper);
  c.start = 1.0;
  c.duration = 0.8;
  c.fade_in = 0.2;
  c.curve = FadeCurve::linear;
  const glm::vec3 target(-20.0f, 130.0f, 30.0f);
  c.params = IkParams{Side::right, target, std::nullopt};
  ASSERT_TRUE(r.timeline.add_controller(Timeline::kRoot, c));
  const auto h = static_cast<std::size_t>(s.find("RightHand"));
  std::vector<glm::quat> mr(s.joint_count());
  std::vector<glm::vec3> mp(s.joint_count());
  auto wrist = [&] {
    LocalToModelJob fk{s.parents, r.rot, r.trans, mr, mp, {}};
    EXPECT_TRUE(fk.Run());
    return mp[h];
  };
  r.at(0.5);
  const glm::vec3 rest = wrist();
  r.at(1.5);
  EXPECT_LT(glm::length(wrist() - target), kIkReachCm);
  r.at(1.1);  // half faded in: between the rest pose and the target
  const glm::vec3 mid = wrist();
  EXPECT_GT(glm::length(mid - target), 1.0f);
  EXPECT_LT(glm::length(mid - target), glm::length(rest - target));
}

TEST(Timeline, IdleFillsWhatSigningLeaves) {
  Rig r;
  const auto a = r.source.add(test::ramp_motion(r.skeleton, 100, 30.0f));
  ControllerSpec idle;
  idle.parts = kAllPartsMask;
  idle.params = IdleControl{};
  ASSERT_TRUE(r.timeline.add_controller(Timeline::kRoot, idle));
  r.play(a, kArm, 0.0);
  r.at(0.5);
  EXPECT_GT(angle_between(r.rot[1], glm::quat(1, 0, 0, 0)), 0.1f);  // spine breathes
  EXPECT_LT(angle_between(r.rot[2], rot_z(80)), kAnimAngleDeg);     // arm signs (frame 50)
  EXPECT_EQ(r.timeline.controller(0).end, kForever);
}

TEST(Timeline, FaceMarkersBlendAndFallBackToNeutral) {
  Skeleton s = test::tiny_skeleton();
  TimelineOptions opt;
  opt.marker_count = 2;
  opt.neutral_markers = {{0, 0, 0}, {10, 0, 0}};
  Timeline tl(s, opt);
  MemoryMotionSource src;
  MarkerSet ms;
  ms.labels = {"a", "b"};
  ms.frame_count = 10;
  for (int f = 0; f < 10; ++f) {
    ms.positions.push_back({static_cast<float>(f), 1, 0});
    ms.positions.push_back({static_cast<float>(f), 2, 0});
    ms.valid.push_back(1);
    ms.valid.push_back(f < 5 ? 1 : 0);
  }
  const auto seq = src.add(test::ramp_motion(s, 10, 0.0f), ms);
  tl.set_source(&src);
  ControllerSpec c;
  c.parts = part_bit(BodyPart::Face);
  c.weight = 0.5f;
  PlaybackParams p;
  p.motion = {seq, 0, 10, 100.0, c.parts};
  c.params = p;
  ASSERT_TRUE(tl.add_controller(Timeline::kRoot, c));
  std::vector<glm::quat> rot(4);
  std::vector<glm::vec3> trans(4), pos(2);
  std::vector<std::uint8_t> valid(2);
  tl.evaluate(0.08, PoseView{rot, trans}, MarkerView{pos, valid});
  // Marker a: (8,1,0) with weight 0.5, neutral (0,0,0) the rest: (4, 0.5, 0). Marker b invalid at
  // frame 8: neutral only.
  EXPECT_NEAR(pos[0].x, 4.0f, 1e-4f);
  EXPECT_NEAR(pos[0].y, 0.5f, 1e-4f);
  EXPECT_NEAR(pos[1].x, 10.0f, 1e-4f);
  EXPECT_EQ(valid[1], 1);
}

}  // namespace
}  // namespace signcom::anim
