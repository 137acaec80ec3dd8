// The pose solver's speed (docs/pose-import.md): frames solved per second, one core, on a real
// signer's file (assets/lexicon/sgg/essen.pose, 73 frames at 24 fps -> 301 frames at 100 Hz) onto
// the sample corpus skeleton, filter and face markers included. Floor: 2,000 frames per second.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "signcom/import/bvh.h"
#include "signcom/import/pose.h"
#include "signcom/posesolve/solver.h"

namespace {

void BM_SolvePose(benchmark::State& state) {
  const std::filesystem::path src(SIGNCOM_SOURCE_DIR);
  auto bvh = signcom::import::read_bvh_file(src / "assets/corpus/take01.bvh");
  auto pose = signcom::import::read_pose_file(src / "assets/lexicon/sgg/essen.pose");
  if (!bvh || !pose) {
    state.SkipWithError("cannot read the bundled files");
    return;
  }
  signcom::posesolve::SolveOptions opt;
  opt.face_neutral = {{"EyeOuterL", {5.0f, 8.0f, 8.5f}},    {"EyeOuterR", {-5.0f, 8.0f, 8.5f}},
                      {"UpperNose", {0.0f, 8.4f, 10.0f}},   {"LipCornerL", {2.25f, 3.3f, 8.6f}},
                      {"LipCornerR", {-2.25f, 3.3f, 8.6f}}, {"Chin", {0.0f, 0.4f, 9.0f}}};
  std::uint32_t frames = 0;
  for (auto _ : state) {
    auto solved = signcom::posesolve::solve_pose(*pose, bvh->motion.skeleton, opt, "essen.pose");
    benchmark::DoNotOptimize(solved);
    frames += solved ? solved->motion.frame_count : 0;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SolvePose)->Unit(benchmark::kMillisecond);

}  // namespace
