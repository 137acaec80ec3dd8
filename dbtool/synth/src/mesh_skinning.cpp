// Skin weights for the sample avatar (see mesh_skinning.h).

#include "mesh_skinning.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <string>
#include <string_view>

#include <glm/geometric.hpp>

namespace signcom::synth::mesh {
namespace {

float segment_distance(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& scale) {
  const glm::vec3 ab = b - a;
  const float len2 = glm::dot(ab, ab);
  const float t = len2 > 1e-12f ? std::clamp(glm::dot(p - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
  return glm::length((p - (a + ab * t)) * scale);
}

}  // namespace

Bones make_bones(const Skeleton& s) {
  const std::size_t n = s.joint_count();
  Bones bones;
  bones.head.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int16_t parent = s.parents[i];
    bones.head[i] =
        parent == kNoParent ? s.offsets[i] : bones.head[static_cast<std::size_t>(parent)] + s.offsets[i];
  }
  bones.tail = bones.head;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::size_t> children;
    for (std::size_t c = i + 1; c < n; ++c) {
      if (s.parents[c] == static_cast<std::int16_t>(i)) children.push_back(c);
    }
    const std::string_view name = s.names[i];
    auto pick = [&](std::string_view child_name) -> bool {
      for (std::size_t c : children) {
        if (s.names[c] == child_name) {
          bones.tail[i] = bones.head[c];
          return true;
        }
      }
      return false;
    };
    if (children.size() == 1) {
      bones.tail[i] = bones.head[children[0]];
      continue;
    }
    if (name == "Hips" && pick("Spine")) continue;
    if (name.starts_with("Spine") && pick("Neck")) continue;
    if (name.ends_with("Hand")) {
      // The hand's bone runs from the wrist to the middle finger's knuckle.
      const int knuckle = s.find(std::string(name) + "Middle1");
      if (knuckle >= 0) {
        bones.tail[i] = bones.head[static_cast<std::size_t>(knuckle)];
        continue;
      }
    }
    bool from_end_site = false;
    for (const Skeleton::EndSite& e : s.end_sites) {
      if (e.parent == static_cast<std::int16_t>(i)) {
        bones.tail[i] = bones.head[i] + e.offset;
        from_end_site = true;
        break;
      }
    }
    if (!from_end_site && !children.empty()) bones.tail[i] = bones.head[children[0]];
  }
  return bones;
}

void skin_rigid(Primitive& prim, std::uint16_t joint) {
  prim.joints.assign(prim.positions.size(), {joint, 0, 0, 0});
  prim.weights.assign(prim.positions.size(), {1.0f, 0.0f, 0.0f, 0.0f});
}

void skin_smooth(Primitive& prim, const Bones& bones, std::span<const Influence> candidates, float falloff) {
  assert(!candidates.empty() && falloff > 0.0f);
  prim.joints.resize(prim.positions.size());
  prim.weights.resize(prim.positions.size());
  std::vector<std::pair<float, std::uint16_t>> scored(candidates.size());
  for (std::size_t v = 0; v < prim.positions.size(); ++v) {
    float d_min = 1e30f;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const std::uint16_t j = candidates[c].joint;
      const float d = segment_distance(prim.positions[v], bones.head[j], bones.tail[j], candidates[c].scale);
      scored[c] = {d, j};
      d_min = std::min(d_min, d);
    }
    for (auto& [d, j] : scored) d = std::exp(-(d - d_min) / falloff);
    // Largest weights first; ties broken by joint index so that the result is deterministic.
    std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    std::array<std::uint16_t, 4> js{0, 0, 0, 0};
    std::array<float, 4> ws{0.0f, 0.0f, 0.0f, 0.0f};
    float sum = 0.0f;
    const std::size_t keep = std::min<std::size_t>(4, scored.size());
    for (std::size_t k = 0; k < keep; ++k) {
      // Weights below 1e-3 of the largest are dropped: they only add cost to the skinning.
      if (scored[k].first < 1e-3f) break;
      js[k] = scored[k].second;
      ws[k] = scored[k].first;
      sum += ws[k];
    }
    for (float& w : ws) w /= sum;
    prim.joints[v] = js;
    prim.weights[v] = ws;
  }
}

}  // namespace signcom::synth::mesh
