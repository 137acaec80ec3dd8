// Decode time of one 64-frame fragment per part type (rotations of a 16-joint fingers part,
// the lower body with its root translation, 43 face markers), smooth synthetic motion at 100 Hz,
// default codec options. Output buffers are allocated once, outside the timed loop.

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "signcom/pack/fragment_codec.h"
#include "signcom/packer/fragment_encoder.h"

namespace {

constexpr std::uint32_t kFrames = 64;

struct Fixture {
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<glm::vec3> markers;
  std::vector<std::uint8_t> valid;
  std::vector<std::byte> payload;
  signcom::pack::FragmentView view;
};

Fixture make(std::uint16_t joints, std::uint16_t translated, std::uint16_t markers) {
  Fixture fx;
  std::vector<glm::quat> rot(std::size_t{kFrames} * joints);
  std::vector<glm::vec3> tr(std::size_t{kFrames} * translated);
  std::vector<glm::vec3> mk(std::size_t{kFrames} * markers);
  for (std::uint32_t f = 0; f < kFrames; ++f) {
    const float t = static_cast<float>(f) * 0.01f;
    for (std::uint16_t j = 0; j < joints; ++j) {
      const float a = static_cast<float>(j);
      rot[f * joints + j] = glm::angleAxis(0.8f * std::sin(2.0f * t + a), glm::vec3(1, 0, 0)) *
                            glm::angleAxis(0.5f * std::cos(1.3f * t + a), glm::vec3(0, 1, 0));
    }
    for (std::uint16_t k = 0; k < translated; ++k) tr[f * translated + k] = glm::vec3(10.0f * t, 90.0f, 3.0f * std::sin(t));
    for (std::uint16_t m = 0; m < markers; ++m) {
      const float a = static_cast<float>(m);
      mk[f * markers + m] = glm::vec3(std::sin(a), 160.0f + 0.3f * std::sin(3.0f * t + a), 8.0f + 0.2f * std::cos(t));
    }
  }
  const std::vector<std::uint8_t> valid(mk.size(), 1);
  signcom::packer::FragmentSource src{kFrames, joints, translated, markers, rot, tr, mk, valid, {}};
  fx.payload = signcom::packer::encode_fragment(src, {}).value();
  fx.rotations.resize(rot.size());
  fx.translations.resize(tr.size());
  fx.markers.resize(mk.size());
  fx.valid.resize(mk.size());
  fx.view = {kFrames, joints, translated, markers, fx.rotations, fx.translations, fx.markers, fx.valid};
  return fx;
}

void run(benchmark::State& state, const Fixture& fx) {
  for (auto _ : state) {
    auto ok = signcom::pack::decode_fragment(fx.payload, fx.view);
    if (!ok) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(fx.rotations.data());
    benchmark::ClobberMemory();
  }
  state.counters["payload_bytes"] = static_cast<double>(fx.payload.size());
}

void BM_DecodeFingers64(benchmark::State& state) {
  static const Fixture fx = make(16, 0, 0);
  run(state, fx);
}
void BM_DecodeLowerBodyWithRoot64(benchmark::State& state) {
  static const Fixture fx = make(9, 1, 0);
  run(state, fx);
}
void BM_DecodeFaceMarkers64(benchmark::State& state) {
  static const Fixture fx = make(0, 0, 43);
  run(state, fx);
}

BENCHMARK(BM_DecodeFingers64);
BENCHMARK(BM_DecodeLowerBodyWithRoot64);
BENCHMARK(BM_DecodeFaceMarkers64);

}  // namespace
