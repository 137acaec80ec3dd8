// No allocation in Timeline::evaluate after warm-up: a counting global operator new in this binary
// (tests/support/alloc_counter.cpp).

#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "signcom/anim/memory_motion_source.h"
#include "signcom/anim/timeline.h"
#include "signcom/synth/skeleton.h"

namespace signcom::anim {
namespace {

Motion wave(const Skeleton& s, std::uint32_t frames) {
  Motion m;
  m.skeleton = s;
  m.frame_count = frames;
  m.animated_translation.assign(s.joint_count(), 0);
  m.animated_translation[0] = 1;
  for (std::uint32_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < s.joint_count(); ++j) {
      m.rotations.push_back(glm::angleAxis(0.01f * static_cast<float>(f + j), glm::vec3(0, 0, 1)));
      m.translations.push_back(s.offsets[j]);
    }
  return m;
}

TEST(TimelineNoAlloc, EvaluateAllocatesNothingAfterWarmUp) {
  const Skeleton s = synth::make_signer_skeleton();
  MemoryMotionSource src;
  const auto seq = src.add(wave(s, 300));
  Timeline tl(s);
  tl.set_source(&src);
  auto hands = tl.add_blender(Timeline::kRoot, {"hands", 2, 1.0f});
  ASSERT_TRUE(hands);
  const PartMask parts[] = {kUpperBodyMask, part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers),
                            part_bit(BodyPart::LeftFingers)};
  for (int i = 0; i < 3; ++i) {
    ControllerSpec c;
    c.parts = parts[i];
    c.start = 0.3 * i;
    c.fade_in = c.fade_out = 0.1;
    PlaybackParams p;
    p.motion = {seq, 0, 300, 100.0, parts[i]};
    p.style = i == 1 ? PlayStyle::reverse : PlayStyle::repeat;
    c.params = p;
    ASSERT_TRUE(tl.add_controller(i == 0 ? Timeline::kRoot : *hands, c));
  }
  ControllerSpec idle;
  idle.parts = kAllPartsMask;
  idle.params = IdleControl{};
  ASSERT_TRUE(tl.add_controller(Timeline::kRoot, idle));
  ControllerSpec ik;
  ik.parts = part_bit(BodyPart::RightUpper);
  ik.start = 1.0;
  ik.duration = 1.0;
  ik.params = IkParams{Side::right, glm::vec3(-20, 130, 30), std::nullopt};
  ASSERT_TRUE(tl.add_controller(Timeline::kRoot, ik));
  ControllerSpec keys;
  keys.parts = part_bit(BodyPart::Head);
  KeyframeParams kp;
  kp.interp = KeyInterp::squad;
  kp.keys = {{0.0, {{static_cast<std::uint16_t>(s.find("Head")), glm::quat(1, 0, 0, 0)}}},
             {1.0, {{static_cast<std::uint16_t>(s.find("Head")), glm::angleAxis(0.3f, glm::vec3(1, 0, 0))}}},
             {2.0, {{static_cast<std::uint16_t>(s.find("Neck")), glm::angleAxis(0.3f, glm::vec3(0, 1, 0))}}}};
  keys.params = kp;
  ASSERT_TRUE(tl.add_controller(Timeline::kRoot, keys));

  std::vector<glm::quat> rot(s.joint_count());
  std::vector<glm::vec3> trans(s.joint_count());
  tl.evaluate(0.0, PoseView{rot, trans});  // warm-up: prepare() sizes the buffers
  const test::AllocationScope allocations;
  for (int f = 0; f < 400; ++f) tl.evaluate(f / 60.0, PoseView{rot, trans});
  EXPECT_EQ(allocations.total_count(), 0u);
}

}  // namespace
}  // namespace signcom::anim
