// Per-frame animation update on the 62-joint signer skeleton: sample 3 layers with part masks from a
// MemoryMotionSource, blend them by Algorithm 1 (partial weights, so every layer slerps), complete
// with the rest pose, generated gaze (on, as the Timeline has it by default: the eyes aimed at the
// playhead and the neck sampled ahead of it at 30 Hz), then forward kinematics to model space.
// Budget <= 10 us for the whole frame (BM_AnimFrame3Layers*). Report: the median of the repetitions.
//
// Two inputs: `wave`, a smooth synthetic motion on every joint (three phases), and `take01`, the
// sample corpus's take (assets/corpus/take01.bvh, 100 Hz, read by the BVH importer), its frames
// [1000 i, 1000 i + 1000) for layer i. BM_AnimFrame3LayersPose plays `pose`: the real lexicon's
// four DSGS signs (assets/lexicon/sgg), pose-imported (MediaPipe keypoints solved onto take01's
// skeleton at 100 Hz by the pose solver, as the lexicon pack holds them), back to back (971 frames),
// frames [1000 i, 1000 i + 1000) of that sequence repeated for layer i.
//
// The stages of one frame run alone in BM_AnimSample (the 3 source samples), BM_AnimBlend (the 3
// layers and the rest pose), BM_AnimGazeTrack (the gaze at the playhead: tracker, head, two eyes) and
// BM_AnimFK (local to model); the neck look-ahead is what BM_AnimFrame3Layers adds to
// BM_AnimFrame3LayersNoGaze beyond BM_AnimGazeTrack. BM_AnimFrame3LayersViewerGaze aims the eyes at
// the viewer point (GazeSource::viewer: no tracker, no look-ahead).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "signcom/anim/blend_job.h"
#include "signcom/anim/gaze_job.h"
#include "signcom/anim/local_to_model_job.h"
#include "signcom/anim/memory_motion_source.h"
#include "signcom/anim/timeline.h"
#include "signcom/import/bvh.h"
#include "signcom/import/pose.h"
#include "signcom/posesolve/solver.h"
#include "signcom/synth/skeleton.h"

namespace {

using namespace signcom;
using namespace signcom::anim;

constexpr std::uint32_t kLayerFrames = 1000;
constexpr double kRate = 100.0;
// The frame step: fractional source frames, so that sampling slerps between frames.
constexpr double kFrameStep = 1.0 / 60.0 + 1e-4;
constexpr float kLayerWeight = 0.7f;
const PartMask kLayerMasks[] = {kUpperBodyMask | part_bit(BodyPart::LowerBody),
                                part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers),
                                part_bit(BodyPart::LeftUpper) | part_bit(BodyPart::LeftFingers)};

enum class Input { wave, take01, pose };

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

// take01 on the signer skeleton (same names and parents; the skeleton's parts and offsets), read once.
const Motion& take01(const Skeleton& s) {
  static const Motion motion = [&] {
    auto bvh = import::read_bvh_file(SIGNCOM_SOURCE_DIR "/assets/corpus/take01.bvh");
    if (!bvh || bvh->motion.skeleton.names != s.names || bvh->motion.skeleton.parents != s.parents ||
        bvh->motion.frame_count < 3 * kLayerFrames) {
      std::fprintf(stderr, "bench_anim: take01.bvh unreadable or not on the signer skeleton\n");
      std::abort();
    }
    Motion m = std::move(bvh->motion);
    m.skeleton = s;
    return m;
  }();
  return motion;
}

// The four DSGS signs solved onto take01's skeleton and put back to back, on the signer skeleton
// (as take01), read and solved once.
const Motion& pose_signs(const Skeleton& s) {
  static const Motion motion = [&] {
    auto bvh = import::read_bvh_file(SIGNCOM_SOURCE_DIR "/assets/corpus/take01.bvh");
    if (!bvh || bvh->motion.skeleton.names != s.names) std::abort();
    Motion all;
    for (const char* name : {"essen", "kinder", "kleine", "pizza"}) {
      const std::string path = std::string(SIGNCOM_SOURCE_DIR "/assets/lexicon/sgg/") + name + ".pose";
      auto pose = import::read_pose_file(path);
      if (!pose) {
        std::fprintf(stderr, "bench_anim: %s\n", pose.error().to_string().c_str());
        std::abort();
      }
      auto solved = posesolve::solve_pose(*pose, bvh->motion.skeleton, {}, path);
      if (!solved) {
        std::fprintf(stderr, "bench_anim: %s\n", solved.error().to_string().c_str());
        std::abort();
      }
      all.frame_time = solved->motion.frame_time;
      all.animated_translation = solved->motion.animated_translation;
      all.frame_count += solved->motion.frame_count;
      all.rotations.insert(all.rotations.end(), solved->motion.rotations.begin(),
                           solved->motion.rotations.end());
      all.translations.insert(all.translations.end(), solved->motion.translations.begin(),
                              solved->motion.translations.end());
    }
    all.skeleton = s;
    return all;
  }();
  return motion;
}

// One layer's clip: kLayerFrames frames.
Motion layer_clip(const Skeleton& s, Input input, int layer) {
  if (input == Input::wave) return wave(s, kLayerFrames, static_cast<float>(layer));
  if (input == Input::pose) {
    const Motion& signs = pose_signs(s);
    const std::size_t n = s.joint_count();
    Motion m;
    m.skeleton = s;
    m.frame_time = signs.frame_time;
    m.frame_count = kLayerFrames;
    m.animated_translation = signs.animated_translation;
    for (std::uint32_t f = 0; f < kLayerFrames; ++f) {
      const auto first = static_cast<std::ptrdiff_t>(
          std::size_t{(kLayerFrames * static_cast<std::uint32_t>(layer) + f) % signs.frame_count} * n);
      const auto count = static_cast<std::ptrdiff_t>(n);
      m.rotations.insert(m.rotations.end(), signs.rotations.begin() + first,
                         signs.rotations.begin() + first + count);
      m.translations.insert(m.translations.end(), signs.translations.begin() + first,
                            signs.translations.begin() + first + count);
    }
    return m;
  }
  const Motion& take = take01(s);
  const std::size_t n = s.joint_count();
  Motion m;
  m.skeleton = s;
  m.frame_time = take.frame_time;
  m.frame_count = kLayerFrames;
  m.animated_translation = take.animated_translation;
  const auto first =
      static_cast<std::ptrdiff_t>(std::size_t{kLayerFrames} * static_cast<std::size_t>(layer) * n);
  const auto count = static_cast<std::ptrdiff_t>(std::size_t{kLayerFrames} * n);
  m.rotations.assign(take.rotations.begin() + first, take.rotations.begin() + first + count);
  m.translations.assign(take.translations.begin() + first, take.translations.begin() + first + count);
  return m;
}

// The frame's inputs: the skeleton, the 3 clips in a MemoryMotionSource and a Timeline playing them.
struct Frame {
  explicit Frame(Input input, GazeSource gaze) : skeleton(synth::make_signer_skeleton()), timeline(skeleton) {
    timeline.set_source(&source);
    timeline.set_gaze_source(gaze);
    for (int i = 0; i < 3; ++i) {
      const auto seq = source.add(layer_clip(skeleton, input, i));
      ControllerSpec c;
      c.parts = kLayerMasks[i];
      c.weight = kLayerWeight;
      PlaybackParams p;
      p.motion = {seq, 0, kLayerFrames, kRate, kLayerMasks[i]};
      p.style = PlayStyle::repeat;
      p.repeat_count = 1u << 30;  // endless for any run length
      c.params = p;
      ok = ok && timeline.add_controller(Timeline::kRoot, c).has_value();
    }
    const std::size_t n = skeleton.joint_count();
    rot.resize(n);
    trans.resize(n);
    model_rot.resize(n);
    model_pos.resize(n);
    timeline.evaluate(0.0, PoseView{rot, trans});
  }
  // The source frame layer `i` samples at time t (the playback controllers' repeat mapping).
  static double source_frame(double t) {
    const double lf = t * kRate;
    return std::min(std::fmod(lf, static_cast<double>(kLayerFrames)), static_cast<double>(kLayerFrames - 1));
  }

  Skeleton skeleton;
  MemoryMotionSource source;
  Timeline timeline;
  bool ok = true;
  std::vector<glm::quat> rot, model_rot;
  std::vector<glm::vec3> trans, model_pos;
};

void run_frames(benchmark::State& state, Input input, GazeSource gaze) {
  Frame f(input, gaze);
  if (!f.ok) state.SkipWithError("add_controller");
  double t = 0.0;
  for (auto _ : state) {
    t += kFrameStep;
    f.timeline.evaluate(t, PoseView{f.rot, f.trans});
    LocalToModelJob fk{f.skeleton.parents, f.rot, f.trans, f.model_rot, f.model_pos, {}};
    fk.Run();
    benchmark::DoNotOptimize(f.model_pos.data());
  }
  state.counters["joints"] = static_cast<double>(f.skeleton.joint_count());
}

void BM_AnimFrame3Layers(benchmark::State& state) {
  run_frames(state, Input::wave, GazeSource::generated);
}
void BM_AnimFrame3LayersNoGaze(benchmark::State& state) {
  run_frames(state, Input::wave, GazeSource::off);
}
void BM_AnimFrame3LayersViewerGaze(benchmark::State& state) {
  run_frames(state, Input::wave, GazeSource::viewer);
}
void BM_AnimFrame3LayersTake01(benchmark::State& state) {
  run_frames(state, Input::take01, GazeSource::generated);
}
void BM_AnimFrame3LayersTake01NoGaze(benchmark::State& state) {
  run_frames(state, Input::take01, GazeSource::off);
}
void BM_AnimFrame3LayersPose(benchmark::State& state) {
  run_frames(state, Input::pose, GazeSource::generated);
}

// The three layers' source samples alone (the controllers' masks, the joint parts only).
void BM_AnimSample(benchmark::State& state) {
  Frame f(Input::take01, GazeSource::off);
  std::vector<glm::quat> rot[3] = {f.rot, f.rot, f.rot};
  std::vector<glm::vec3> trans[3] = {f.trans, f.trans, f.trans};
  double t = 0.0;
  for (auto _ : state) {
    t += kFrameStep;
    const double frame = Frame::source_frame(t);
    for (std::uint32_t i = 0; i < 3; ++i)
      f.source.sample(i, frame, kLayerMasks[i], PoseView{rot[i], trans[i]});
    benchmark::DoNotOptimize(rot[2].data());
  }
}

// Algorithm 1 alone: the three layers (mask x weight) and the rest pose, on take01 poses.
void BM_AnimBlend(benchmark::State& state) {
  Frame f(Input::take01, GazeSource::off);
  const std::size_t n = f.skeleton.joint_count();
  const SkeletonMasks masks(f.skeleton);
  std::vector<glm::quat> rot[3];
  std::vector<glm::vec3> trans[3];
  std::vector<float> weights[3];
  for (std::uint32_t i = 0; i < 3; ++i) {
    rot[i] = f.rot;
    trans[i] = f.trans;
    f.source.sample(i, 123.4, kLayerMasks[i], PoseView{rot[i], trans[i]});
    weights[i].assign(n, 0.0f);
    masks.fill_weights(kLayerMasks[i], kLayerWeight, weights[i]);
  }
  // The rest pose as the Timeline holds it: blend groups, written once.
  std::vector<BlendGroup> rest(blend_group_count(n)), acc(blend_group_count(n));
  write_groups(std::vector<glm::quat>(n, glm::quat(1, 0, 0, 0)), f.skeleton.offsets, rest);
  const std::vector<float> ones(n, 1.0f);
  std::vector<glm::quat> out_rot(n);
  std::vector<glm::vec3> out_trans(n);
  // The Timeline's order: fewer parts first (default_priority), then the later added.
  const int order[] = {2, 1, 0};
  for (auto _ : state) {
    reset_accumulation(acc);
    for (const int i : order) {
      BlendLayerJob job{rot[i], trans[i], {}, weights[i], acc};
      job.Run();
    }
    BlendLayerJob rest_layer{{}, {}, rest, ones, acc};
    rest_layer.Run();
    read_pose(acc, out_rot, out_trans);
    benchmark::DoNotOptimize(out_rot.data());
  }
}

// The gaze at the playhead alone: the tracker's decision and gaze point, the head's model transform
// and the two eyes aimed, with a new neck sample every other frame (30 Hz at 60 Hz).
void BM_AnimGazeTrack(benchmark::State& state) {
  Frame f(Input::take01, GazeSource::off);
  const Skeleton& s = f.skeleton;
  const int head = s.find("Head"), hand = s.find("RightHand");
  const int eyes[] = {s.find("LeftEye"), s.find("RightEye")};
  // Neck samples of the take, 0.23 s ahead of each frame.
  constexpr int kSamples = 512;
  struct Neck {
    glm::quat frame;
    glm::vec3 eye, hand;
  };
  std::vector<Neck> necks(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    f.timeline.evaluate(k / 30.0, PoseView{f.rot, f.trans});
    glm::quat r;
    glm::vec3 p, left, right, hp;
    joint_to_model(s.parents, f.rot, f.trans, head, r, p);
    joint_to_model(s.parents, f.rot, f.trans, eyes[0], r, left);
    joint_to_model(s.parents, f.rot, f.trans, eyes[1], r, right);
    joint_to_model(s.parents, f.rot, f.trans, hand, r, hp);
    joint_to_model(s.parents, f.rot, f.trans, head, r, p);
    necks[static_cast<std::size_t>(k)] = {r, 0.5f * (left + right), hp};
  }
  GazeParams params;
  GazeTracker tracker;
  tracker.prepare(params);
  const glm::quat eye_rest(1, 0, 0, 0);
  double t = 0.0;
  std::uint64_t frame = 0;
  for (auto _ : state) {
    t += kFrameStep;
    if (frame++ % 2 == 0) {
      const Neck& nk = necks[(frame / 2) % kSamples];
      tracker.push(t + tracker.horizon(), nk.frame, nk.eye, nk.hand);
    }
    const glm::vec3 target = tracker.update(t);
    glm::quat r;
    glm::vec3 p;
    joint_to_model(s.parents, f.rot, f.trans, head, r, p);
    for (const int e : eyes) {
      glm::quat out;
      EyeAimJob job;
      job.head_model = r;
      job.eye_rest_local = eye_rest;
      job.eye_position = p + r * f.trans[static_cast<std::size_t>(e)];
      job.target = target;
      job.eye_local = &out;
      job.Run();
      benchmark::DoNotOptimize(out);
    }
  }
}

// Forward kinematics alone, on a take01 pose.
void BM_AnimFK(benchmark::State& state) {
  Frame f(Input::take01, GazeSource::off);
  f.timeline.evaluate(12.34, PoseView{f.rot, f.trans});
  for (auto _ : state) {
    LocalToModelJob fk{f.skeleton.parents, f.rot, f.trans, f.model_rot, f.model_pos, {}};
    fk.Run();
    benchmark::DoNotOptimize(f.model_pos.data());
  }
}

#define SIGNCOM_ANIM_BENCH(fn) \
  BENCHMARK(fn)->Repetitions(9)->DisplayAggregatesOnly(true)->Unit(benchmark::kMicrosecond)
SIGNCOM_ANIM_BENCH(BM_AnimFrame3Layers);
SIGNCOM_ANIM_BENCH(BM_AnimFrame3LayersNoGaze);
SIGNCOM_ANIM_BENCH(BM_AnimFrame3LayersViewerGaze);
SIGNCOM_ANIM_BENCH(BM_AnimFrame3LayersTake01);
SIGNCOM_ANIM_BENCH(BM_AnimFrame3LayersTake01NoGaze);
SIGNCOM_ANIM_BENCH(BM_AnimFrame3LayersPose);
SIGNCOM_ANIM_BENCH(BM_AnimSample);
SIGNCOM_ANIM_BENCH(BM_AnimBlend);
SIGNCOM_ANIM_BENCH(BM_AnimGazeTrack);
SIGNCOM_ANIM_BENCH(BM_AnimFK);

}  // namespace
