// Loading a real avatar from memory: assets/avatars/VALID_White_F_1_Casual.glb (glTF-Transform
// output: EXT_meshopt_compression, KHR_mesh_quantization, three 2048x2048 EXT_texture_webp
// images, 65 morph targets on the head). Budget <= 300 ms (median) on the 2-core machine: the
// player loads its avatar once at start. The file is read before the timed loop. Baseline in the
// same run: the generated signer (assets/avatar/signer.glb, 2.8 MB, no compression, no texture).
//
//   build/<dir>/tests/bench/bench_avatar_load

#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "signcom/render/avatar.h"

namespace {

void load(benchmark::State& state, const std::string& file) {
  const std::string path = std::string(SIGNCOM_SOURCE_DIR) + "/" + file;
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (bytes.empty()) {
    state.SkipWithError(("cannot read " + path).c_str());
    return;
  }
  for (auto _ : state) {
    auto avatar = signcom::render::load_avatar_from_memory(bytes, file);
    if (!avatar) {
      state.SkipWithError(avatar.error().to_string().c_str());
      return;
    }
    benchmark::DoNotOptimize(avatar->meshes.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(bytes.size()));
}

}  // namespace

void bench_avatar_load(benchmark::State& state) {
  load(state, "assets/avatars/VALID_White_F_1_Casual.glb");
}
void bench_avatar_load_signer_baseline(benchmark::State& state) {
  load(state, "assets/avatar/signer.glb");
}

BENCHMARK(bench_avatar_load)->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5);
BENCHMARK(bench_avatar_load_signer_baseline)->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5);
