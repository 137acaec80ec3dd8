// Decode time of one 64-frame fragment per part type (rotations of a 16-joint fingers part,
// the lower body with its root translation, 43 face markers), smooth synthetic motion at 100 Hz,
// default codec options; and decode time per pose, all joints, of real clips (pirouette.bvh, 43
// joints, 120 fps; the sample corpus's take01.bvh, 62 joints, 100 Hz; the real lexicon's four DSGS
// signs, pose-imported: assets/lexicon/sgg's MediaPipe keypoints solved onto take01's skeleton at
// 100 Hz by the pose solver, as the lexicon pack holds them, each its own clip) cut as the packer
// cuts them (one fragment per body part and block of PackInput{}.fragment_frames frames, per-joint
// rotation precision from the skeleton), every part of every block decoded per iteration: the
// us_per_pose counter is the time per iteration over the clips' frames. Output buffers are
// allocated once, outside the timed loop; max_error_mm is the model-space error over joints and
// end sites.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../support/cmu_parts.h"
#include "signcom/core/skeleton.h"
#include "signcom/import/bvh.h"
#include "signcom/import/pose.h"
#include "signcom/pack/fragment_codec.h"
#include "signcom/packer/fragment_encoder.h"
#include "signcom/packer/pack_writer.h"
#include "signcom/posesolve/solver.h"
#include "signcom/synth/skeleton.h"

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
    for (std::uint16_t k = 0; k < translated; ++k)
      tr[f * translated + k] = glm::vec3(10.0f * t, 90.0f, 3.0f * std::sin(t));
    for (std::uint16_t m = 0; m < markers; ++m) {
      const float a = static_cast<float>(m);
      mk[f * markers + m] =
          glm::vec3(std::sin(a), 160.0f + 0.3f * std::sin(3.0f * t + a), 8.0f + 0.2f * std::cos(t));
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

// Clips encoded as the packer encodes them (each on its own, as one sequence each), with decode
// buffers for every fragment.
struct ClipFixture {
  std::vector<signcom::Motion> motions;
  std::uint64_t frames = 0, joint_frames = 0;  // over all clips
  std::vector<std::vector<std::byte>> payloads;
  std::vector<signcom::pack::FragmentBuffers> buffers;
  std::vector<signcom::pack::FragmentView> views;
  std::size_t bytes = 0;
  double max_error_mm = 0.0;
};

signcom::Motion read_clip(const std::string& path) {
  auto file = signcom::import::read_bvh_file(path);
  if (!file) {
    std::fprintf(stderr, "bench_codec: %s\n", file.error().to_string().c_str());
    std::abort();
  }
  return std::move(file->motion);
}

// Calls part(first, n, joints, translated) for each fragment of `m`: blocks of the packer's default
// length, then body parts in order.
template <class Part>
void for_each_fragment(const signcom::Motion& m, Part part) {
  const std::size_t jc = m.joint_count();
  const std::uint32_t block = signcom::packer::PackInput{}.fragment_frames;
  for (std::uint32_t first = 0; first < m.frame_count; first += block) {
    const std::uint32_t n = std::min(block, m.frame_count - first);
    for (int p = 0; p < signcom::kBodyPartCount; ++p) {
      std::vector<std::size_t> joints, translated;
      for (std::size_t j = 0; j < jc; ++j) {
        if (static_cast<int>(m.skeleton.parts[j]) != p) continue;
        joints.push_back(j);
        if (m.animated_translation[j]) translated.push_back(j);
      }
      if (!joints.empty()) part(first, n, joints, translated);
    }
  }
}

ClipFixture make_clips(std::vector<signcom::Motion> motions) {
  ClipFixture fx;
  fx.motions = std::move(motions);
  for (const signcom::Motion& m : fx.motions) {
    const std::size_t jc = m.joint_count();
    fx.frames += m.frame_count;
    fx.joint_frames += std::uint64_t{m.frame_count} * jc;
    const std::vector<float> precision = signcom::packer::rotation_precision_from_skeleton(m.skeleton);
    for_each_fragment(m, [&](std::uint32_t first, std::uint32_t n, const std::vector<std::size_t>& joints,
                             const std::vector<std::size_t>& translated) {
      std::vector<float> part_precision;
      for (const std::size_t j : joints) part_precision.push_back(precision[j]);
      std::vector<glm::quat> rot(std::size_t{n} * joints.size());
      std::vector<glm::vec3> tr(std::size_t{n} * translated.size());
      for (std::uint32_t f = 0; f < n; ++f) {
        for (std::size_t k = 0; k < joints.size(); ++k)
          rot[f * joints.size() + k] = m.rotations[(first + f) * jc + joints[k]];
        for (std::size_t k = 0; k < translated.size(); ++k) {
          tr[f * translated.size() + k] = m.translations[(first + f) * jc + translated[k]];
        }
      }
      const signcom::packer::FragmentSource src{n,
                                                static_cast<std::uint16_t>(joints.size()),
                                                static_cast<std::uint16_t>(translated.size()),
                                                0,
                                                rot,
                                                tr,
                                                {},
                                                {},
                                                part_precision};
      auto payload = signcom::packer::encode_fragment(src, {});
      if (!payload) std::abort();
      fx.bytes += payload->size();
      fx.payloads.push_back(std::move(*payload));
      fx.buffers.emplace_back();
    });
  }
  // Views point into the buffers: taken after the vector stopped growing.
  std::size_t i = 0;
  for (const signcom::Motion& m : fx.motions) {
    const std::size_t jc = m.joint_count();
    signcom::Motion decoded = m;
    for_each_fragment(m, [&](std::uint32_t first, std::uint32_t n, const std::vector<std::size_t>& joints,
                             const std::vector<std::size_t>& translated) {
      signcom::pack::FragmentView shape;
      shape.frame_count = n;
      shape.joint_count = static_cast<std::uint16_t>(joints.size());
      shape.translated_count = static_cast<std::uint16_t>(translated.size());
      const signcom::pack::FragmentView v = fx.buffers[i].fit(shape);
      if (!signcom::pack::decode_fragment(fx.payloads[i], v)) std::abort();
      for (std::uint32_t f = 0; f < n; ++f) {
        for (std::size_t k = 0; k < joints.size(); ++k) {
          decoded.rotations[(first + f) * jc + joints[k]] = v.rotations[f * joints.size() + k];
        }
        for (std::size_t k = 0; k < translated.size(); ++k) {
          decoded.translations[(first + f) * jc + translated[k]] = v.translations[f * translated.size() + k];
        }
      }
      fx.views.push_back(v);
      ++i;
    });
    const std::size_t points = jc + m.skeleton.end_sites.size();
    std::vector<glm::vec3> a(points), b(points);
    for (std::uint32_t f = 0; f < m.frame_count; ++f) {
      signcom::model_space_positions(m.skeleton, m.frame_rotations(f), m.frame_translations(f), a);
      signcom::model_space_positions(m.skeleton, decoded.frame_rotations(f), decoded.frame_translations(f),
                                     b);
      for (std::size_t k = 0; k < points; ++k) {
        fx.max_error_mm = std::max(fx.max_error_mm, 10.0 * static_cast<double>(glm::length(a[k] - b[k])));
      }
    }
  }
  return fx;
}

ClipFixture make_clip(signcom::Motion motion) {
  std::vector<signcom::Motion> one;
  one.push_back(std::move(motion));
  return make_clips(std::move(one));
}

// take01's skeleton (the sample corpus's) with the signer skeleton's parts (same joint names).
void assign_signer_parts(signcom::Skeleton& s) {
  const signcom::Skeleton signer = signcom::synth::make_signer_skeleton();
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    const int k = signer.find(s.names[j]);
    if (k < 0) std::abort();
    s.parts[j] = signer.parts[static_cast<std::size_t>(k)];
  }
}

const ClipFixture& pirouette() {
  static const ClipFixture fx = [] {
    signcom::Motion m = read_clip(SIGNCOM_TEST_DATA "/bvh/pirouette.bvh");
    for (std::size_t j = 0; j < m.joint_count(); ++j)
      m.skeleton.parts[j] = signcom::test::cmu_part(m.skeleton.names[j]);
    return make_clip(std::move(m));
  }();
  return fx;
}

// take01 of the sample corpus on the signer skeleton's parts (same joint names).
const ClipFixture& take01() {
  static const ClipFixture fx = [] {
    signcom::Motion m = read_clip(SIGNCOM_SOURCE_DIR "/assets/corpus/take01.bvh");
    assign_signer_parts(m.skeleton);
    return make_clip(std::move(m));
  }();
  return fx;
}

// The real lexicon's four DSGS signs (assets/lexicon/sgg, index order; MediaPipe Holistic keypoints
// of real signers), each solved by the pose solver onto take01's skeleton at 100 Hz in centimetres:
// the motion `signcom-dbtool pack assets/lexicon/lexicon.toml` packs for them (its face markers
// aside). 301 + 184 + 269 + 217 frames.
const ClipFixture& lexicon_signs() {
  static const ClipFixture fx = [] {
    signcom::Skeleton skeleton = read_clip(SIGNCOM_SOURCE_DIR "/assets/corpus/take01.bvh").skeleton;
    assign_signer_parts(skeleton);
    std::vector<signcom::Motion> signs;
    for (const char* name : {"essen", "kinder", "kleine", "pizza"}) {
      const std::string path = std::string(SIGNCOM_SOURCE_DIR "/assets/lexicon/sgg/") + name + ".pose";
      auto pose = signcom::import::read_pose_file(path);
      if (!pose) {
        std::fprintf(stderr, "bench_codec: %s\n", pose.error().to_string().c_str());
        std::abort();
      }
      auto solved = signcom::posesolve::solve_pose(*pose, skeleton, {}, path);
      if (!solved) {
        std::fprintf(stderr, "bench_codec: %s\n", solved.error().to_string().c_str());
        std::abort();
      }
      signs.push_back(std::move(solved->motion));
    }
    return make_clips(std::move(signs));
  }();
  return fx;
}

void run_clip(benchmark::State& state, const ClipFixture& fx) {
  for (auto _ : state) {
    for (std::size_t i = 0; i < fx.payloads.size(); ++i) {
      if (!signcom::pack::decode_fragment(fx.payloads[i], fx.views[i])) state.SkipWithError("decode failed");
      benchmark::DoNotOptimize(fx.views[i].rotations.data());
    }
    benchmark::ClobberMemory();
  }
  const double raw28 = static_cast<double>(fx.joint_frames) * 28.0;
  state.counters["us_per_pose"] =
      benchmark::Counter(static_cast<double>(fx.frames) * 1e-6,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["bytes"] = static_cast<double>(fx.bytes);
  state.counters["ratio_raw28"] = raw28 / static_cast<double>(fx.bytes);
  state.counters["max_error_mm"] = fx.max_error_mm;
}

void BM_DecodePosePirouette(benchmark::State& state) {
  run_clip(state, pirouette());
}
void BM_DecodePoseTake01(benchmark::State& state) {
  run_clip(state, take01());
}
void BM_DecodePoseLexiconSigns(benchmark::State& state) {
  run_clip(state, lexicon_signs());
}

BENCHMARK(BM_DecodePosePirouette);
BENCHMARK(BM_DecodePoseTake01);
BENCHMARK(BM_DecodePoseLexiconSigns);

}  // namespace
