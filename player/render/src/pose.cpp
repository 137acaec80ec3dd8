#include "signcom/render/pose.h"

#include <algorithm>
#include <cassert>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

namespace signcom::render {

AvatarPose AvatarPose::rest(const Avatar& avatar) {
  AvatarPose pose;
  pose.locals.resize(avatar.nodes.size());
  pose.weights.resize(avatar.meshes.size());
  for (std::size_t m = 0; m < avatar.meshes.size(); ++m)
    pose.weights[m].resize(avatar.meshes[m].target_count());
  pose.reset(avatar);
  return pose;
}

void AvatarPose::reset(const Avatar& avatar) {
  assert(locals.size() == avatar.nodes.size() && weights.size() == avatar.meshes.size());
  for (std::size_t i = 0; i < locals.size(); ++i) locals[i] = avatar.nodes[i].rest;
  for (std::size_t m = 0; m < weights.size(); ++m) {
    std::copy(avatar.meshes[m].default_weights.begin(), avatar.meshes[m].default_weights.end(),
              weights[m].begin());
  }
}

namespace {

glm::mat4 to_matrix(const Transform& t) {
  glm::mat4 m = glm::mat4_cast(t.rotation);
  m[0] *= t.scale.x;
  m[1] *= t.scale.y;
  m[2] *= t.scale.z;
  m[3] = glm::vec4(t.translation, 1.0f);
  return m;
}

// Key interval containing `t`: index k with times[k] <= t < times[k+1] and the blend factor.
std::size_t find_key(std::span<const float> times, float t, float& u) {
  if (t <= times.front() || times.size() == 1) {
    u = 0.0f;
    return 0;
  }
  if (t >= times.back()) {
    u = 1.0f;
    return times.size() - 2;
  }
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times.begin()) - 1;
  const float dt = times[k + 1] - times[k];
  u = dt > 0.0f ? (t - times[k]) / dt : 0.0f;
  return k;
}

// Value element `c` of key `k` (the value, not a tangent, for cubic splines).
float key_value(const AnimationChannel& ch, std::size_t k, std::size_t c) {
  const bool cubic = ch.interpolation == AnimationChannel::Interpolation::cubic_spline;
  return cubic ? ch.values[(k * 3 + 1) * ch.components + c] : ch.values[k * ch.components + c];
}

// Samples channel `ch` at `t` into `out` (ch.components floats).
void sample_channel(const AnimationChannel& ch, float t, std::span<float> out) {
  float u = 0.0f;
  const std::size_t k = find_key(ch.times, t, u);
  const std::size_t n = ch.components;
  if (ch.times.size() == 1 || ch.interpolation == AnimationChannel::Interpolation::step) {
    const std::size_t key = (ch.times.size() > 1 && u >= 1.0f) ? k + 1 : k;
    for (std::size_t c = 0; c < n; ++c) out[c] = key_value(ch, key, c);
    return;
  }
  if (ch.interpolation == AnimationChannel::Interpolation::cubic_spline) {
    const float dt = ch.times[k + 1] - ch.times[k];
    const float u2 = u * u;
    const float u3 = u2 * u;
    const float h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
    for (std::size_t c = 0; c < n; ++c) {
      const float p0 = ch.values[(k * 3 + 1) * n + c];
      const float m0 = ch.values[(k * 3 + 2) * n + c] * dt;  // out-tangent of key k
      const float p1 = ch.values[((k + 1) * 3 + 1) * n + c];
      const float m1 = ch.values[((k + 1) * 3 + 0) * n + c] * dt;  // in-tangent of key k+1
      out[c] = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;
    }
    return;
  }
  if (ch.path == AnimationChannel::Path::rotation) {
    const glm::quat a(key_value(ch, k, 3), key_value(ch, k, 0), key_value(ch, k, 1), key_value(ch, k, 2));
    const glm::quat b(key_value(ch, k + 1, 3), key_value(ch, k + 1, 0), key_value(ch, k + 1, 1),
                      key_value(ch, k + 1, 2));
    const glm::quat q = glm::slerp(a, b, u);
    out[0] = q.x;
    out[1] = q.y;
    out[2] = q.z;
    out[3] = q.w;
    return;
  }
  for (std::size_t c = 0; c < n; ++c) out[c] = key_value(ch, k, c) * (1.0f - u) + key_value(ch, k + 1, c) * u;
}

}  // namespace

void world_matrices(const Avatar& avatar, const AvatarPose& pose, std::span<glm::mat4> out) {
  assert(out.size() == avatar.nodes.size() && pose.locals.size() == avatar.nodes.size());
  for (std::size_t i = 0; i < avatar.nodes.size(); ++i) {
    const int p = avatar.nodes[i].parent;
    const glm::mat4 local = to_matrix(pose.locals[i]);
    out[i] = p == kNone ? local : out[static_cast<std::size_t>(p)] * local;
  }
}

void joint_matrices(const Avatar& avatar, int skin, std::span<const glm::mat4> world,
                    std::span<glm::mat4> out) {
  const Skin& s = avatar.skins[static_cast<std::size_t>(skin)];
  assert(out.size() == s.joints.size());
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    out[j] = world[static_cast<std::size_t>(s.joints[j])] * s.inverse_bind[j];
  }
}

void sample_animation(const Avatar& avatar, int animation, float time, AvatarPose& pose) {
  const Animation& anim = avatar.animations[static_cast<std::size_t>(animation)];
  const float t = std::clamp(time, 0.0f, anim.duration);
  for (const AnimationChannel& ch : anim.channels) {
    const std::size_t node = static_cast<std::size_t>(ch.node);
    switch (ch.path) {
      case AnimationChannel::Path::translation: {
        float v[3];
        sample_channel(ch, t, v);
        pose.locals[node].translation = glm::vec3(v[0], v[1], v[2]);
        break;
      }
      case AnimationChannel::Path::scale: {
        float v[3];
        sample_channel(ch, t, v);
        pose.locals[node].scale = glm::vec3(v[0], v[1], v[2]);
        break;
      }
      case AnimationChannel::Path::rotation: {
        float v[4];
        sample_channel(ch, t, v);
        pose.locals[node].rotation = glm::normalize(glm::quat(v[3], v[0], v[1], v[2]));
        break;
      }
      case AnimationChannel::Path::weights: {
        const int mesh = avatar.nodes[node].mesh;
        if (mesh == kNone) break;
        std::vector<float>& w = pose.weights[static_cast<std::size_t>(mesh)];
        if (w.size() == ch.components) sample_channel(ch, t, w);
        break;
      }
    }
  }
}

}  // namespace signcom::render
