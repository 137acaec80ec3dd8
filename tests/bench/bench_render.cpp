// Renderer benchmarks on the headless display (Mesa llvmpipe here; information, not a budget: it
// is a CPU rasteriser), and the CPU time per frame spent outside the GL driver (budget <= 1 ms at
// 1280x720, docs/rendering.md): retargeting a corpus pose, binding face weights, world and joint
// matrices, active-morph selection (Renderer::prepare).
//
//   LIBGL_ALWAYS_SOFTWARE=1 build/<dir>/tests/bench/bench_render

#include <cmath>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <GLES3/gl3.h>
#include <benchmark/benchmark.h>
#include <glm/gtc/quaternion.hpp>

#include "signcom/platform/display.h"
#include "signcom/render/avatar.h"
#include "signcom/render/pose.h"
#include "signcom/render/renderer.h"
#include "signcom/render/retarget.h"
#include "signcom/synth/face_rig.h"
#include "signcom/synth/skeleton.h"

namespace {

using namespace signcom;

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

// Everything a frame needs, made once.
struct Scene {
  Skeleton corpus = synth::make_signer_skeleton();
  render::Avatar avatar;
  std::unique_ptr<render::Retargeter> retarget;
  std::unique_ptr<render::FaceBinding> face;
  std::vector<std::string> face_names;
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<float> weights;
  render::AvatarPose pose;

  bool load() {
    auto a = render::load_avatar(std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatar/signer.glb");
    if (!a) return false;
    avatar = std::move(*a);
    auto r = render::Retargeter::create(corpus, avatar, render::RigMap::same_names(corpus));
    if (!r) return false;
    retarget = std::make_unique<render::Retargeter>(std::move(*r));
    for (std::string_view n : synth::arkit_blendshape_names()) face_names.emplace_back(n);
    face = std::make_unique<render::FaceBinding>(render::FaceBinding::create(avatar, face_names));
    rotations.assign(corpus.joint_count(), glm::quat(1, 0, 0, 0));
    translations = corpus.offsets;
    weights.assign(face_names.size(), 0.0f);
    pose = render::AvatarPose::rest(avatar);
    return true;
  }

  // A moving pose: every joint turns a little, 10 face weights active.
  void animate(int frame) {
    const float t = 0.02f * static_cast<float>(frame);
    for (std::size_t j = 0; j < rotations.size(); ++j) {
      rotations[j] =
          glm::angleAxis(0.2f * std::sin(t + 0.3f * static_cast<float>(j)), glm::vec3(0.0f, 0.0f, 1.0f));
    }
    for (std::size_t k = 0; k < 10; ++k) weights[k * 5] = 0.5f + 0.5f * std::sin(t + static_cast<float>(k));
    retarget->apply(rotations, translations, pose);
    face->apply(weights, pose);
  }
};

void BM_RenderFrameLlvmpipe(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const int h = static_cast<int>(state.range(1));
  platform::DisplayOptions o;
  o.width = w;
  o.height = h;
  auto display = platform::open_display(platform::DisplayKind::headless, o);
  if (!display) {
    state.SkipWithError(display.error().to_string().c_str());
    return;
  }
  Scene scene;
  if (!scene.load()) {
    state.SkipWithError("cannot load the avatar");
    return;
  }
  auto renderer = render::Renderer::create(scene.avatar, w, h, render::RenderOptions{});
  if (!renderer) {
    state.SkipWithError(renderer.error().to_string().c_str());
    return;
  }
  int frame = 0;
  double cpu_outside = 0.0;
  double cpu_thread = 0.0;
  for (auto _ : state) {
    const double t0 = thread_cpu_us();
    scene.animate(frame++);
    renderer->prepare(scene.pose);
    const double t1 = thread_cpu_us();
    renderer->submit((*display)->framebuffer());
    glFinish();
    (void)(*display)->present();
    cpu_outside += t1 - t0;
    cpu_thread += thread_cpu_us() - t0;
  }
  state.counters["cpu_outside_gl_us"] = benchmark::Counter(cpu_outside / static_cast<double>(frame));
  state.counters["frame_thread_cpu_us"] = benchmark::Counter(cpu_thread / static_cast<double>(frame));
  state.counters["draw_calls"] = renderer->last_frame().draw_calls;
  state.counters["msaa"] = renderer->samples();
}
BENCHMARK(BM_RenderFrameLlvmpipe)
    ->Args({320, 240})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The CPU work of a frame outside the GL driver at 1280x720 (the budget): retarget + face + prepare.
void BM_FrameCpuOutsideGl(benchmark::State& state) {
  platform::DisplayOptions o;
  o.width = 1280;
  o.height = 720;
  auto display = platform::open_display(platform::DisplayKind::headless, o);
  if (!display) {
    state.SkipWithError(display.error().to_string().c_str());
    return;
  }
  Scene scene;
  if (!scene.load()) {
    state.SkipWithError("cannot load the avatar");
    return;
  }
  auto renderer = render::Renderer::create(scene.avatar, 1280, 720, render::RenderOptions{});
  if (!renderer) {
    state.SkipWithError(renderer.error().to_string().c_str());
    return;
  }
  int frame = 0;
  for (auto _ : state) {
    scene.animate(frame++);
    renderer->prepare(scene.pose);
    benchmark::DoNotOptimize(renderer->last_frame().active_morph_targets);
  }
}
BENCHMARK(BM_FrameCpuOutsideGl)->Unit(benchmark::kMicrosecond);

}  // namespace
