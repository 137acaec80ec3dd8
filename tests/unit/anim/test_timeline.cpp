// The Timeline: playback styles frame for frame, fades, priorities, nested blenders, underruns, IK
// and markers, against hand-computed poses over ramp motions (frame f = base + f degrees about Z);
// idle ambient motion switched off and on.

#include <algorithm>
#include <cmath>
#include <cstdio>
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

TEST(Timeline, ALongStoryGivesTheSamePosesInAnyOrderOfTimes) {
  // 60 overlapping signs, some in a nested blender, some that repeat forever: one timeline evaluated
  // at times in order, another at the same times jumping back and forth, a fresh one per time. They
  // agree exactly, and each evaluation prefetches every window [start - prefetch_ahead, end] holding
  // its time, once.
  const auto build = [](Rig& r) {
    const auto a = r.source.add(test::ramp_motion(r.skeleton, 50, 0.0f));
    const auto b = r.source.add(test::ramp_motion(r.skeleton, 50, 40.0f));
    auto hands = r.timeline.add_blender(Timeline::kRoot, {"hands", 5, 0.7f});
    EXPECT_TRUE(hands);
    for (int i = 0; i < 60; ++i) {
      const double start = 0.3 * i;
      const PlayStyle style = i % 17 == 3 ? PlayStyle::repeat : PlayStyle::once;
      r.play(i % 2 == 0 ? a : b, i % 3 == 0 ? kArm : kAllPartsMask & ~part_bit(BodyPart::Face), start, style,
             i % 4 == 1 ? *hands : Timeline::kRoot, 0.1, 0.1);
    }
  };
  std::vector<double> times;
  for (double t = -1.0; t < 20.0; t += 0.37) times.push_back(t);
  std::vector<double> jumping = times;
  for (std::size_t i = 0; i + 1 < jumping.size(); i += 3)
    std::swap(jumping[i], jumping[jumping.size() - 1 - i]);
  Rig ordered, jumps;
  build(ordered);
  build(jumps);
  const auto windows_at = [](const Timeline& tl, double t) {
    std::uint64_t n = 0;
    for (std::size_t c = 0; c < tl.controller_count(); ++c) {
      const ControllerInfo info = tl.controller(static_cast<ControllerId>(c));
      if (t >= info.start - tl.options().prefetch_ahead && t <= info.end) ++n;
    }
    return n;
  };
  std::vector<std::vector<glm::quat>> in_order;
  for (double t : times) {
    const std::uint64_t before = ordered.source.prefetch_calls();
    ordered.at(t);
    EXPECT_EQ(ordered.source.prefetch_calls() - before, windows_at(ordered.timeline, t)) << t;
    in_order.push_back(ordered.rot);
  }
  for (double t : jumping) {
    jumps.at(t);
    Rig fresh;
    build(fresh);
    fresh.at(t);
    const std::size_t k = static_cast<std::size_t>(std::find(times.begin(), times.end(), t) - times.begin());
    for (std::size_t j = 0; j < jumps.rot.size(); ++j) {
      EXPECT_EQ(jumps.rot[j], in_order[k][j]) << "t " << t << " joint " << j;
      EXPECT_EQ(fresh.rot[j], in_order[k][j]) << "t " << t << " joint " << j;
    }
  }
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
  EXPECT_EQ(r.timeline.add_controller(Timeline::kRoot, c).error().code,
            ErrorCode::not_found);  // no arm chain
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

// An idle controller on every part over the rest pose, from time 0, evaluated at 100 Hz up to `until`
// with idle motion switched off at `off_at` (never when negative); returns the pose at each frame.
struct IdleRun {
  std::vector<std::vector<glm::quat>> rot;
  std::vector<std::vector<glm::vec3>> trans;
  std::vector<float> blink;
  std::vector<float> amount;
};
IdleRun run_idle(double off_at, double until, double fade = 0.5) {
  TimelineOptions o;
  o.idle_fade_time = fade;
  Rig r;
  r.timeline = Timeline(r.skeleton, o);
  r.timeline.set_source(&r.source);
  ControllerSpec idle;
  idle.parts = kAllPartsMask;
  idle.params = IdleControl{};
  EXPECT_TRUE(r.timeline.add_controller(Timeline::kRoot, idle));
  IdleRun run;
  const int frames = static_cast<int>(std::lround(until * 100.0));
  for (int f = 0; f <= frames; ++f) {
    if (off_at >= 0.0 && f == static_cast<int>(std::lround(off_at * 100.0)))
      r.timeline.set_idle_motion(false);
    const FrameInfo info = r.at(f * 0.01);
    run.rot.push_back(r.rot);
    run.trans.push_back(r.trans);
    run.blink.push_back(info.blink);
    run.amount.push_back(r.timeline.idle_amount());
  }
  return run;
}

// Largest per-frame joint rotation change over frames [first, last].
float largest_step(const IdleRun& run, std::size_t first, std::size_t last) {
  float worst = 0.0f;
  for (std::size_t f = first; f <= last; ++f)
    for (std::size_t j = 0; j < run.rot[f].size(); ++j)
      worst = std::max(worst, angle_between(run.rot[f][j], run.rot[f - 1][j]));
  return worst;
}

TEST(Timeline, IdleMotionOffHoldsTheStillBasePose) {
  const IdleRun on = run_idle(-1.0, 12.0), off = run_idle(1.0, 12.0);
  // Idle on: the ambient offsets move the pose between two frames far apart, and it blinks.
  float on_diff = 0.0f, on_blink = 0.0f;
  for (std::size_t j = 0; j < on.rot[200].size(); ++j)
    on_diff = std::max(on_diff, angle_between(on.rot[200][j], on.rot[700][j]));
  for (float b : on.blink) on_blink = std::max(on_blink, b);
  EXPECT_GT(on_diff, 0.05f);
  EXPECT_GT(on_blink, 0.5f);
  // Idle off from 1 s, faded over 0.5 s: after the fade every frame is the rest (base) pose, no blink.
  const Skeleton s = test::tiny_skeleton();
  EXPECT_GT(off.amount[120], 0.0f);
  EXPECT_LT(off.amount[120], 1.0f);
  for (std::size_t f = 151; f < off.rot.size(); ++f) {
    ASSERT_EQ(off.rot[f], off.rot[150]) << f;
    ASSERT_EQ(off.trans[f], off.trans[150]) << f;
    EXPECT_EQ(off.blink[f], 0.0f) << f;
  }
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    EXPECT_EQ(off.rot[700][j], glm::quat(1, 0, 0, 0)) << j;
    EXPECT_EQ(off.trans[700][j], s.offsets[j]) << j;
  }
  // Before the switch both runs are the same; the fade has no jump (a switch at once has).
  EXPECT_EQ(off.rot[99], on.rot[99]);
  const float faded = largest_step(off, 100, 160), snapped = largest_step(run_idle(1.0, 1.6, 0.0), 100, 160);
  std::printf("idle fade: largest joint step %.3f deg faded, %.3f deg at once\n", static_cast<double>(faded),
              static_cast<double>(snapped));
  EXPECT_LT(faded, 0.1f);
  EXPECT_GT(snapped, 0.5f);
}

TEST(Timeline, IdleMotionSettableOnAFreshTimelineAndBackOn) {
  Rig r;
  ControllerSpec idle;
  idle.parts = kAllPartsMask;
  idle.params = IdleControl{};
  ASSERT_TRUE(r.timeline.add_controller(Timeline::kRoot, idle));
  r.timeline.set_idle_motion(false);  // before the first evaluate(): no fade
  EXPECT_FALSE(r.timeline.idle_motion());
  r.at(1.0 / 60.0);
  const std::vector<glm::quat> first = r.rot;
  EXPECT_EQ(r.timeline.idle_amount(), 0.0f);
  r.at(1.0 / 60.0 + 0.01);
  for (int f = 1; f <= 500; ++f) EXPECT_EQ(r.at(f * 0.01).blink, 0.0f);
  EXPECT_EQ(r.rot, first);
  r.timeline.set_idle_motion(true);  // fades back in over 0.5 s
  r.at(5.01);
  EXPECT_GT(r.timeline.idle_amount(), 0.0f);
  EXPECT_LT(r.timeline.idle_amount(), 0.01f);
  for (int f = 502; f <= 560; ++f) r.at(f * 0.01);
  EXPECT_EQ(r.timeline.idle_amount(), 1.0f);
  EXPECT_GT(angle_between(r.rot[1], first[1]), 0.05f);  // the spine breathes again
  r.timeline.set_idle_motion(false, true);              // immediate
  r.at(5.61);
  EXPECT_EQ(r.rot, first);
}

}  // namespace
}  // namespace signcom::anim
