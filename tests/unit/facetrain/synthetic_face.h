#pragma once
// Face training data for tests, from the synthetic face rig (dbtool/synth face_rig): smooth random
// blendshape keys, the 43 marker sites deformed by them (nonlinear in the weights), in millimetres,
// carried by a slowly moving head, with marker noise, label swaps between nearest neighbours and
// dropouts, like the sample corpus's takes.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "signcom/facetrain/face_data.h"
#include "signcom/synth/face_rig.h"

namespace signcom::test {

struct SyntheticFaceOptions {
  std::uint32_t seed = 1;
  std::uint32_t frames = 1500;
  float noise_mm = 0.3f;
  int swaps = 3;
  int dropouts = 6;
  float head_degrees = 4.0f;
  // ARKit indices of the blendshapes that vary (the dataset's blendshapes, in this order); empty:
  // all 52.
  std::vector<std::size_t> shapes;
};

inline std::vector<std::size_t> synthetic_shapes(const SyntheticFaceOptions& o) {
  std::vector<std::size_t> s = o.shapes;
  if (s.empty())
    for (std::size_t i = 0; i < static_cast<std::size_t>(synth::kArkitBlendshapeCount); ++i) s.push_back(i);
  return s;
}

// Twelve shapes that move markers by several millimetres (blinks, jaw, smile, pucker, brows, cheeks).
inline std::vector<std::size_t> observable_shapes() {
  std::vector<std::size_t> out;
  const auto names = synth::arkit_blendshape_names();
  for (std::string_view n :
       {"eyeBlinkLeft", "eyeBlinkRight", "jawOpen", "jawLeft", "mouthSmileLeft", "mouthSmileRight",
        "mouthFunnel", "mouthPucker", "browInnerUp", "browDownLeft", "browOuterUpRight", "cheekPuff"})
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) out.push_back(i);
  return out;
}

inline facetrain::FaceTake synthetic_face_take(const std::string& name, const SyntheticFaceOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  const auto sites = synth::face_marker_sites();
  const std::vector<std::size_t> shapes = synthetic_shapes(o);
  const std::size_t n = sites.size(), k = shapes.size();
  facetrain::FaceTake t;
  t.name = name;
  t.frames = o.frames;
  t.markers.resize(std::size_t{o.frames} * n);
  t.valid.assign(std::size_t{o.frames} * n, 1);
  t.weights.assign(std::size_t{o.frames} * k, 0.0f);
  std::vector<float> from(synth::kArkitBlendshapeCount, 0.0f), to(from), w(from);
  std::uint32_t key0 = 0, key1 = 0;
  for (std::uint32_t f = 0; f < o.frames; ++f) {
    if (f >= key1) {
      from = to;
      std::fill(to.begin(), to.end(), 0.0f);
      const int count = 1 + static_cast<int>(uni(rng) * 4.99f);
      for (int c = 0; c < count; ++c)
        to[shapes[static_cast<std::size_t>(uni(rng) * static_cast<float>(k) * 0.999f)]] =
            0.2f + 0.8f * uni(rng);
      key0 = f;
      key1 = f + 40 + static_cast<std::uint32_t>(uni(rng) * 50.0f);
    }
    const float u = static_cast<float>(f - key0) / static_cast<float>(key1 - key0);
    const float s = u * u * (3.0f - 2.0f * u);
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = from[i] + (to[i] - from[i]) * s;
    for (std::size_t i = 0; i < k; ++i) t.weights[std::size_t{f} * k + i] = w[shapes[i]];
    const float tf = static_cast<float>(f) * 0.01f;
    const float deg = o.head_degrees * 0.01745329f;
    const glm::quat head = glm::angleAxis(deg * std::sin(tf * 1.3f), glm::vec3(1, 0, 0)) *
                           glm::angleAxis(deg * std::sin(tf * 0.7f + 1.0f), glm::vec3(0, 1, 0));
    const glm::vec3 pos(20.0f * std::sin(tf * 0.3f), 1600.0f, 5.0f * std::cos(tf * 0.4f));
    for (std::size_t m = 0; m < n; ++m) {
      const glm::vec3 local = synth::deform_face_point(sites[m].neutral, w) * 10.0f;
      t.markers[std::size_t{f} * n + m] =
          pos + head * local + glm::vec3(gauss(rng), gauss(rng), gauss(rng)) * o.noise_mm;
    }
  }
  for (int s = 0; s < o.swaps && o.frames > 200; ++s) {
    const std::size_t a = 1 + static_cast<std::size_t>(uni(rng) * static_cast<float>(n - 1) * 0.999f);
    std::size_t b = a;
    float best = 1e9f;
    for (std::size_t m = 1; m < n; ++m) {
      const float d = glm::length(sites[m].neutral - sites[a].neutral);
      if (m != a && d < best) best = d, b = m;
    }
    const std::uint32_t len = 20 + static_cast<std::uint32_t>(uni(rng) * 60.0f);
    const std::uint32_t f0 = static_cast<std::uint32_t>(uni(rng) * static_cast<float>(o.frames - len - 1));
    for (std::uint32_t f = f0; f < f0 + len; ++f)
      std::swap(t.markers[std::size_t{f} * n + a], t.markers[std::size_t{f} * n + b]);
  }
  for (int d = 0; d < o.dropouts && o.frames > 100; ++d) {
    const std::size_t m = 1 + static_cast<std::size_t>(uni(rng) * static_cast<float>(n - 1) * 0.999f);
    const std::uint32_t len = 5 + static_cast<std::uint32_t>(uni(rng) * 35.0f);
    const std::uint32_t f0 = static_cast<std::uint32_t>(uni(rng) * static_cast<float>(o.frames - len - 1));
    for (std::uint32_t f = f0; f < f0 + len; ++f) {
      t.valid[std::size_t{f} * n + m] = 0;
      t.markers[std::size_t{f} * n + m] = glm::vec3(0.0f);
    }
  }
  return t;
}

// A training take and a held-out take with different seeds (and a larger head motion held out).
inline facetrain::FaceDataset synthetic_face_dataset(const SyntheticFaceOptions& train,
                                                     SyntheticFaceOptions test) {
  facetrain::FaceDataset ds;
  for (const synth::FaceMarkerSite& s : synth::face_marker_sites()) ds.marker_names.emplace_back(s.name);
  ds.reference_marker = 0;
  const auto names = synth::arkit_blendshape_names();
  for (std::size_t i : synthetic_shapes(train)) ds.blendshape_names.emplace_back(names[i]);
  test.shapes = train.shapes;
  ds.takes.push_back(synthetic_face_take("face_training", train));
  if (test.frames > 0) ds.takes.push_back(synthetic_face_take("held_out", test));
  ds.training_take = 0;
  return ds;
}

}  // namespace signcom::test
