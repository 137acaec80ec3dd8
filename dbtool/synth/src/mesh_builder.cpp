// Shape builders for the sample avatar (see mesh_builder.h).

#include "mesh_builder.h"

#include <cassert>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace signcom::synth::mesh {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Superellipse profile: sign(t) |t|^(2 / exponent).
float profile(float t, float exponent) {
  const float a = std::pow(std::abs(t), 2.0f / exponent);
  return t < 0.0f ? -a : a;
}

// Any unit vector perpendicular to unit `d`.
glm::vec3 perpendicular(const glm::vec3& d) {
  const glm::vec3 ref = std::abs(d.y) < 0.9f ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(1.0f, 0.0f, 0.0f);
  return glm::normalize(glm::cross(ref, d));
}

}  // namespace

std::uint32_t Primitive::add_vertex(const glm::vec3& p) {
  positions.push_back(p);
  return static_cast<std::uint32_t>(positions.size() - 1);
}

void Primitive::add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  indices.push_back(a);
  indices.push_back(b);
  indices.push_back(c);
}

void Primitive::append(const Primitive& other) {
  const auto base = static_cast<std::uint32_t>(positions.size());
  const bool skinned = joints.size() == positions.size() && other.joints.size() == other.positions.size();
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  if (skinned) {
    joints.insert(joints.end(), other.joints.begin(), other.joints.end());
    weights.insert(weights.end(), other.weights.begin(), other.weights.end());
  }
  for (std::uint32_t i : other.indices) indices.push_back(base + i);
}

void Primitive::flip_winding() {
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) std::swap(indices[t + 1], indices[t + 2]);
  for (glm::vec3& n : normals) n = -n;
}

void compute_normals(std::span<const glm::vec3> positions, std::span<const std::uint32_t> indices,
                     std::vector<glm::vec3>& normals) {
  normals.assign(positions.size(), glm::vec3(0.0f));
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const std::uint32_t a = indices[t];
    const std::uint32_t b = indices[t + 1];
    const std::uint32_t c = indices[t + 2];
    assert(a < positions.size() && b < positions.size() && c < positions.size());
    const glm::vec3 n = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
    normals[a] += n;
    normals[b] += n;
    normals[c] += n;
  }
  for (glm::vec3& n : normals) {
    const float l = glm::length(n);
    n = l > 1e-12f ? n / l : glm::vec3(0.0f, 0.0f, 1.0f);
  }
}

Primitive loft(std::span<const Ring> rings, int around, float cap_start_depth, float cap_end_depth) {
  assert(rings.size() >= 2 && around >= 3);
  Primitive out;
  const auto n = static_cast<std::uint32_t>(around);
  for (const Ring& r : rings) {
    for (int k = 0; k < around; ++k) {
      const float phi = 2.0f * kPi * static_cast<float>(k) / static_cast<float>(around);
      out.add_vertex(r.centre + r.u * (r.ru * profile(std::cos(phi), r.exponent)) +
                     r.v * (r.rv * profile(std::sin(phi), r.exponent)));
    }
  }
  const auto ring_count = static_cast<std::uint32_t>(rings.size());
  for (std::uint32_t i = 0; i + 1 < ring_count; ++i) {
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t a = i * n + k;
      const std::uint32_t b = i * n + (k + 1) % n;
      const std::uint32_t c = (i + 1) * n + k;
      const std::uint32_t d = (i + 1) * n + (k + 1) % n;
      out.add_triangle(a, b, c);
      out.add_triangle(b, d, c);
    }
  }
  if (cap_start_depth >= 0.0f) {
    const glm::vec3 axis = glm::normalize(rings[1].centre - rings[0].centre);
    const std::uint32_t pole = out.add_vertex(rings[0].centre - axis * cap_start_depth);
    for (std::uint32_t k = 0; k < n; ++k) out.add_triangle(pole, (k + 1) % n, k);
  }
  if (cap_end_depth >= 0.0f) {
    const Ring& last = rings[rings.size() - 1];
    const glm::vec3 axis = glm::normalize(last.centre - rings[rings.size() - 2].centre);
    const std::uint32_t pole = out.add_vertex(last.centre + axis * cap_end_depth);
    const std::uint32_t base = (ring_count - 1) * n;
    for (std::uint32_t k = 0; k < n; ++k) out.add_triangle(pole, base + k, base + (k + 1) % n);
  }
  compute_normals(out.positions, out.indices, out.normals);
  return out;
}

Primitive capsule(const glm::vec3& a, const glm::vec3& b, float ra, float rb, int around, int along) {
  const glm::vec3 d = glm::normalize(b - a);
  const glm::vec3 u = perpendicular(d);
  const glm::vec3 v = glm::cross(d, u);
  constexpr int kCap = 3;
  std::vector<Ring> rings;
  for (int j = 1; j <= kCap; ++j) {  // start cap, from near the pole to the equator
    const float t = -0.5f * kPi + 0.5f * kPi * static_cast<float>(j) / kCap;
    rings.push_back({a + d * (ra * std::sin(t)), u, v, ra * std::cos(t), ra * std::cos(t)});
  }
  for (int j = 1; j < along; ++j) {
    const float s = static_cast<float>(j) / static_cast<float>(along);
    const float r = ra + (rb - ra) * s;
    rings.push_back({a + (b - a) * s, u, v, r, r});
  }
  for (int j = 0; j < kCap; ++j) {  // end cap, from the equator toward the pole
    const float t = 0.5f * kPi * static_cast<float>(j) / kCap;
    rings.push_back({b + d * (rb * std::sin(t)), u, v, rb * std::cos(t), rb * std::cos(t)});
  }
  const float start_depth = ra * (1.0f - std::cos(0.5f * kPi / kCap));
  const float end_depth = rb * (1.0f - std::sin(0.5f * kPi * (kCap - 1) / kCap));
  return loft(rings, around, start_depth, end_depth);
}

Primitive superellipsoid(const glm::vec3& centre, const glm::vec3& radii, float exponent, int stacks,
                         int slices) {
  assert(stacks >= 3);
  std::vector<Ring> rings;
  for (int j = 1; j < stacks; ++j) {
    const float beta = -0.5f * kPi + kPi * static_cast<float>(j) / static_cast<float>(stacks);
    const float c = profile(std::cos(beta), exponent);
    rings.push_back({centre + glm::vec3(0.0f, radii.y * profile(std::sin(beta), exponent), 0.0f),
                     glm::vec3(0.0f, 0.0f, 1.0f), glm::vec3(1.0f, 0.0f, 0.0f), radii.z * c, radii.x * c,
                     exponent});
  }
  const float start_depth = radii.y + (rings.front().centre.y - centre.y);
  const float end_depth = radii.y - (rings.back().centre.y - centre.y);
  return loft(rings, slices, start_depth, end_depth);
}

Primitive sphere_band(const glm::vec3& centre, float radius, float theta0, float theta1, int stacks,
                      int slices) {
  assert(stacks >= 1 && theta1 > theta0);
  const bool front_pole = theta0 <= 1e-6f;
  const bool back_pole = theta1 >= kPi - 1e-6f;
  std::vector<Ring> rings;
  for (int j = 0; j <= stacks; ++j) {
    if ((j == 0 && front_pole) || (j == stacks && back_pole)) continue;
    const float t = theta0 + (theta1 - theta0) * static_cast<float>(j) / static_cast<float>(stacks);
    rings.push_back({centre + glm::vec3(0.0f, 0.0f, radius * std::cos(t)), glm::vec3(0.0f, 1.0f, 0.0f),
                     glm::vec3(1.0f, 0.0f, 0.0f), radius * std::sin(t), radius * std::sin(t)});
  }
  const float start_depth = front_pole ? radius - (rings.front().centre.z - centre.z) : -1.0f;
  const float end_depth = back_pole ? radius + (rings.back().centre.z - centre.z) : -1.0f;
  Primitive out = loft(rings, slices, start_depth, end_depth);
  for (std::size_t i = 0; i < out.positions.size(); ++i)
    out.normals[i] = glm::normalize(out.positions[i] - centre);
  return out;
}

}  // namespace signcom::synth::mesh
