#pragma once
// Four quaternions or vectors at a time, one per lane (private to signcom::anim): loads and stores
// from the jobs' glm arrays and the slerp the jobs share. slerp() here agrees with detail::slerp
// (quat_math.h) to within 1e-6 per component on unit quaternions: the same shorter-arc flip, the same
// normalised-lerp threshold, and arc cosine and sine by polynomials accurate to float precision.

#include <cstddef>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "simd4.h"

namespace signcom::anim::simd {

struct Q4 {
  F4 x, y, z, w;
};
struct V4 {
  F4 x, y, z;
};

static_assert(sizeof(glm::quat) == 4 * sizeof(float) && sizeof(glm::vec3) == 3 * sizeof(float));

inline Q4 load_quats(const glm::quat* q0, const glm::quat* q1, const glm::quat* q2, const glm::quat* q3) {
  // glm::quat keeps x, y, z, w in this order in memory.
  Q4 r{load(&q0->x), load(&q1->x), load(&q2->x), load(&q3->x)};
  transpose(r.x, r.y, r.z, r.w);
  return r;
}
inline Q4 load_quats(const glm::quat* q) {
  return load_quats(q, q + 1, q + 2, q + 3);
}
inline void store_quats(Q4 r, glm::quat* q0, glm::quat* q1, glm::quat* q2, glm::quat* q3) {
  transpose(r.x, r.y, r.z, r.w);
  store(&q0->x, r.x);
  store(&q1->x, r.y);
  store(&q2->x, r.z);
  store(&q3->x, r.w);
}
inline void store_quats(const Q4& r, glm::quat* q) {
  store_quats(r, q, q + 1, q + 2, q + 3);
}

inline V4 load_vecs(const glm::vec3* v0, const glm::vec3* v1, const glm::vec3* v2, const glm::vec3* v3) {
  alignas(16) float x[4] = {v0->x, v1->x, v2->x, v3->x}, y[4] = {v0->y, v1->y, v2->y, v3->y},
                    z[4] = {v0->z, v1->z, v2->z, v3->z};
  return {load(x), load(y), load(z)};
}
inline V4 load_vecs(const glm::vec3* v) {
  V4 r;
  load3(&v->x, r.x, r.y, r.z);
  return r;
}
inline void store_vecs(const V4& r, glm::vec3* v0, glm::vec3* v1, glm::vec3* v2, glm::vec3* v3) {
  alignas(16) float x[4], y[4], z[4];
  store(x, r.x);
  store(y, r.y);
  store(z, r.z);
  glm::vec3* out[4] = {v0, v1, v2, v3};
  for (int i = 0; i < 4; ++i) *out[i] = glm::vec3(x[i], y[i], z[i]);
}
inline void store_vecs(const V4& r, glm::vec3* v) {
  store3(&v->x, r.x, r.y, r.z);
}

inline Q4 select(F4 mask, const Q4& a, const Q4& b) {
  return {select(mask, a.x, b.x), select(mask, a.y, b.y), select(mask, a.z, b.z), select(mask, a.w, b.w)};
}
inline V4 select(F4 mask, const V4& a, const V4& b) {
  return {select(mask, a.x, b.x), select(mask, a.y, b.y), select(mask, a.z, b.z)};
}
inline F4 dot(const Q4& a, const Q4& b) {
  return (a.w * b.w + a.x * b.x) + (a.y * b.y + a.z * b.z);
}

// Arc cosine on [0, 1] (half-angle form above 0.5), absolute error under 3e-7.
inline F4 acos01(F4 c) {
  const F4 half = splat(0.5f);
  const F4 high = gt(c, half);
  const F4 z = select(high, half * (splat(1.0f) - c), c * c);
  const F4 s = select(high, sqrt(z), c);
  const F4 p = ((((splat(4.2163199048e-2f) * z + splat(2.4181311049e-2f)) * z + splat(4.5470025998e-2f)) * z +
                 splat(7.4953002686e-2f)) *
                    z +
                splat(1.6666752422e-1f));
  const F4 a = s + s * z * p;  // asin(s)
  return select(high, a + a, splat(1.57079632679f) - a);
}

// Sine on [0, pi / 2], absolute error under 2e-7.
inline F4 sin_quadrant(F4 x) {
  const F4 x2 = x * x;
  const F4 p =
      splat(1.0f) + x2 * (splat(-1.0f / 6.0f) +
                          x2 * (splat(1.0f / 120.0f) +
                                x2 * (splat(-1.0f / 5040.0f) +
                                      x2 * (splat(1.0f / 362880.0f) + x2 * splat(-1.0f / 39916800.0f)))));
  return x * p;
}

// Spherical linear interpolation on the shorter arc, lane by lane, t in [0, 1] (see the header note).
inline Q4 slerp(const Q4& a, Q4 b, F4 t) {
  F4 c = dot(a, b);
  const F4 flip = lt(c, splat(0.0f));
  b = {negate_where(flip, b.x), negate_where(flip, b.y), negate_where(flip, b.z), negate_where(flip, b.w)};
  c = negate_where(flip, c);
  const F4 near = gt(c, splat(0.99996f));
  const int near_lanes = bits(near);
  const F4 one = splat(1.0f), u = one - t;
  // Near: the normalised lerp.
  Q4 l{a.x * u + b.x * t, a.y * u + b.y * t, a.z * u + b.z * t, a.w * u + b.w * t};
  if (near_lanes != 0) {
    const F4 inv = one / sqrt(dot(l, l));
    l = {l.x * inv, l.y * inv, l.z * inv, l.w * inv};
    if (near_lanes == 0xF) return l;
  }
  // Apart: sin((1 - t) angle) / sin(angle) and sin(t angle) / sin(angle).
  const F4 capped = min(c, splat(0.99996f));
  const F4 angle = acos01(capped);
  const F4 s = one / sqrt((one - capped) * (one + capped));  // 1 / sin(angle), alongside the arc cosine
  const F4 wa = sin_quadrant(u * angle) * s, wb = sin_quadrant(t * angle) * s;
  const Q4 r{a.x * wa + b.x * wb, a.y * wa + b.y * wb, a.z * wa + b.z * wb, a.w * wa + b.w * wb};
  return near_lanes == 0 ? r : select(near, l, r);
}

}  // namespace signcom::anim::simd
