// Per-frame animation update (issue 4): sample 3 layers with part masks from a MemoryMotionSource,
// blend them by Algorithm 1 (partial weights, so every layer slerps), complete with the rest pose,
// then forward kinematics to model space, on the 62-joint signer skeleton. Budget <= 10 us, aim
// 2.5 us (ozz-animation's figure for this workload). Report: the median of the repetitions.

#include <vector>

#include <benchmark/benchmark.h>

#include "signcom/anim/local_to_model_job.h"
#include "signcom/anim/memory_motion_source.h"
#include "signcom/anim/timeline.h"
#include "signcom/synth/skeleton.h"

namespace {

using namespace signcom;
using namespace signcom::anim;

Motion wave(const Skeleton& s, std::uint32_t frames, float phase) {
  Motion m;
  m.skeleton = s;
  m.frame_count = frames;
  m.animated_translation.assign(s.joint_count(), 0);
  m.animated_translation[0] = 1;
  for (std::uint32_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < s.joint_count(); ++j) {
      const float a = 0.02f * static_cast<float>(f) + phase + 0.1f * static_cast<float>(j);
      m.rotations.push_back(glm::normalize(glm::quat(1.0f, 0.3f * std::sin(a), 0.2f * std::cos(a), 0.1f)));
      m.translations.push_back(s.offsets[j]);
    }
  return m;
}

void BM_AnimFrame3Layers(benchmark::State& state) {
  const Skeleton s = synth::make_signer_skeleton();
  MemoryMotionSource src;
  Timeline tl(s);
  tl.set_source(&src);
  const PartMask masks[] = {kUpperBodyMask | part_bit(BodyPart::LowerBody),
                            part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers),
                            part_bit(BodyPart::LeftUpper) | part_bit(BodyPart::LeftFingers)};
  for (int i = 0; i < 3; ++i) {
    const auto seq = src.add(wave(s, 1000, static_cast<float>(i)));
    ControllerSpec c;
    c.parts = masks[i];
    c.weight = 0.7f;
    PlaybackParams p;
    p.motion = {seq, 0, 1000, 100.0, masks[i]};
    p.style = PlayStyle::repeat;
    p.repeat_count = 100;
    c.params = p;
    if (!tl.add_controller(Timeline::kRoot, c)) state.SkipWithError("add_controller");
  }
  const std::size_t n = s.joint_count();
  std::vector<glm::quat> rot(n), model_rot(n);
  std::vector<glm::vec3> trans(n), model_pos(n);
  tl.evaluate(0.0, PoseView{rot, trans});
  double t = 0.0;
  for (auto _ : state) {
    t += 1.0 / 60.0 + 1e-4;  // fractional frames: slerp between source frames
    tl.evaluate(t, PoseView{rot, trans});
    LocalToModelJob fk{s.parents, rot, trans, model_rot, model_pos, {}};
    fk.Run();
    benchmark::DoNotOptimize(model_pos.data());
  }
  state.counters["joints"] = static_cast<double>(n);
}
BENCHMARK(BM_AnimFrame3Layers)->Repetitions(9)->ReportAggregatesOnly(true)->Unit(benchmark::kMicrosecond);

}  // namespace
