#pragma once
// Four-lane float vectors for the jobs' inner loops (private to signcom::anim). The backend is
// chosen here and nowhere else: SSE2 on x86-64, NEON on arm64, plain arrays elsewhere. Every
// backend gives the same results: only IEEE single-precision add, subtract, multiply, divide,
// square root, min, max and selects are used, lane by lane. Defining SIGNCOM_ANIM_SIMD_SCALAR picks
// the plain arrays everywhere.

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(SIGNCOM_ANIM_SIMD_SCALAR)
#elif defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define SIGNCOM_ANIM_SIMD_SSE2 1
#elif defined(__ARM_NEON) && defined(__aarch64__)
#include <arm_neon.h>
#define SIGNCOM_ANIM_SIMD_NEON 1
#endif

namespace signcom::anim::simd {

#if defined(SIGNCOM_ANIM_SIMD_SSE2)

struct F4 {
  __m128 v;
};
inline F4 splat(float a) {
  return {_mm_set1_ps(a)};
}
inline F4 load(const float* p) {
  return {_mm_loadu_ps(p)};
}
inline void store(float* p, F4 a) {
  _mm_storeu_ps(p, a.v);
}
inline F4 operator+(F4 a, F4 b) {
  return {_mm_add_ps(a.v, b.v)};
}
inline F4 operator-(F4 a, F4 b) {
  return {_mm_sub_ps(a.v, b.v)};
}
inline F4 operator*(F4 a, F4 b) {
  return {_mm_mul_ps(a.v, b.v)};
}
inline F4 operator/(F4 a, F4 b) {
  return {_mm_div_ps(a.v, b.v)};
}
inline F4 min(F4 a, F4 b) {
  return {_mm_min_ps(a.v, b.v)};
}
inline F4 max(F4 a, F4 b) {
  return {_mm_max_ps(a.v, b.v)};
}
inline F4 sqrt(F4 a) {
  return {_mm_sqrt_ps(a.v)};
}
// Comparisons give lane masks (all bits set where true; false where either side is NaN).
inline F4 gt(F4 a, F4 b) {
  return {_mm_cmpgt_ps(a.v, b.v)};
}
inline F4 le(F4 a, F4 b) {
  return {_mm_cmple_ps(a.v, b.v)};
}
inline F4 lt(F4 a, F4 b) {
  return {_mm_cmplt_ps(a.v, b.v)};
}
// Lanes of `a` where `mask` is set, else of `b`.
inline F4 select(F4 mask, F4 a, F4 b) {
  return {_mm_or_ps(_mm_and_ps(mask.v, a.v), _mm_andnot_ps(mask.v, b.v))};
}
// `a` with its sign flipped where `mask` is set.
inline F4 negate_where(F4 mask, F4 a) {
  return {_mm_xor_ps(a.v, _mm_and_ps(mask.v, _mm_set1_ps(-0.0f)))};
}
// Bit i set where lane i of the mask is set.
inline int bits(F4 mask) {
  return _mm_movemask_ps(mask.v);
}
// Twelve floats x0 y0 z0 x1 ... z3 into (x, y, z) lanes, and back.
inline void load3(const float* p, F4& x, F4& y, F4& z) {
  const __m128 a = _mm_loadu_ps(p), b = _mm_loadu_ps(p + 4), c = _mm_loadu_ps(p + 8);
  x.v = _mm_shuffle_ps(a, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 1, 2, 2)), _MM_SHUFFLE(2, 0, 3, 0));
  y.v = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 1, 1)),
                       _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 2, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
  z.v = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2)),
                       _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 3, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0));
}
inline void store3(float* p, F4 x, F4 y, F4 z) {
  _mm_storeu_ps(p,
                _mm_shuffle_ps(_mm_shuffle_ps(x.v, y.v, _MM_SHUFFLE(0, 0, 0, 0)),
                               _mm_shuffle_ps(z.v, x.v, _MM_SHUFFLE(1, 1, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0)));
  _mm_storeu_ps(p + 4,
                _mm_shuffle_ps(_mm_shuffle_ps(y.v, z.v, _MM_SHUFFLE(1, 1, 1, 1)),
                               _mm_shuffle_ps(x.v, y.v, _MM_SHUFFLE(2, 2, 2, 2)), _MM_SHUFFLE(2, 0, 2, 0)));
  _mm_storeu_ps(p + 8,
                _mm_shuffle_ps(_mm_shuffle_ps(z.v, x.v, _MM_SHUFFLE(3, 3, 2, 2)),
                               _mm_shuffle_ps(y.v, z.v, _MM_SHUFFLE(3, 3, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0)));
}
inline void transpose(F4& a, F4& b, F4& c, F4& d) {
  const __m128 t0 = _mm_unpacklo_ps(a.v, b.v), t1 = _mm_unpacklo_ps(c.v, d.v);
  const __m128 t2 = _mm_unpackhi_ps(a.v, b.v), t3 = _mm_unpackhi_ps(c.v, d.v);
  a.v = _mm_movelh_ps(t0, t1);
  b.v = _mm_movehl_ps(t1, t0);
  c.v = _mm_movelh_ps(t2, t3);
  d.v = _mm_movehl_ps(t3, t2);
}

#elif defined(SIGNCOM_ANIM_SIMD_NEON)

struct F4 {
  float32x4_t v;
};
inline F4 splat(float a) {
  return {vdupq_n_f32(a)};
}
inline F4 load(const float* p) {
  return {vld1q_f32(p)};
}
inline void store(float* p, F4 a) {
  vst1q_f32(p, a.v);
}
inline F4 operator+(F4 a, F4 b) {
  return {vaddq_f32(a.v, b.v)};
}
inline F4 operator-(F4 a, F4 b) {
  return {vsubq_f32(a.v, b.v)};
}
inline F4 operator*(F4 a, F4 b) {
  return {vmulq_f32(a.v, b.v)};
}
inline F4 operator/(F4 a, F4 b) {
  return {vdivq_f32(a.v, b.v)};
}
inline F4 min(F4 a, F4 b) {
  return {vminnmq_f32(a.v, b.v)};
}
inline F4 max(F4 a, F4 b) {
  return {vmaxnmq_f32(a.v, b.v)};
}
inline F4 sqrt(F4 a) {
  return {vsqrtq_f32(a.v)};
}
inline F4 gt(F4 a, F4 b) {
  return {vreinterpretq_f32_u32(vcgtq_f32(a.v, b.v))};
}
inline F4 le(F4 a, F4 b) {
  return {vreinterpretq_f32_u32(vcleq_f32(a.v, b.v))};
}
inline F4 lt(F4 a, F4 b) {
  return {vreinterpretq_f32_u32(vcltq_f32(a.v, b.v))};
}
inline F4 select(F4 mask, F4 a, F4 b) {
  return {vbslq_f32(vreinterpretq_u32_f32(mask.v), a.v, b.v)};
}
inline F4 negate_where(F4 mask, F4 a) {
  const uint32x4_t sign = vandq_u32(vreinterpretq_u32_f32(mask.v), vdupq_n_u32(0x80000000u));
  return {vreinterpretq_f32_u32(veorq_u32(vreinterpretq_u32_f32(a.v), sign))};
}
inline int bits(F4 mask) {
  const uint32x4_t m = vshrq_n_u32(vreinterpretq_u32_f32(mask.v), 31);
  return static_cast<int>(vgetq_lane_u32(m, 0) | (vgetq_lane_u32(m, 1) << 1) | (vgetq_lane_u32(m, 2) << 2) |
                          (vgetq_lane_u32(m, 3) << 3));
}
inline void load3(const float* p, F4& x, F4& y, F4& z) {
  const float32x4x3_t v = vld3q_f32(p);
  x.v = v.val[0];
  y.v = v.val[1];
  z.v = v.val[2];
}
inline void store3(float* p, F4 x, F4 y, F4 z) {
  float32x4x3_t v;
  v.val[0] = x.v;
  v.val[1] = y.v;
  v.val[2] = z.v;
  vst3q_f32(p, v);
}
inline void transpose(F4& a, F4& b, F4& c, F4& d) {
  const float32x4_t t0 = vzip1q_f32(a.v, b.v), t1 = vzip1q_f32(c.v, d.v);
  const float32x4_t t2 = vzip2q_f32(a.v, b.v), t3 = vzip2q_f32(c.v, d.v);
  a.v = vreinterpretq_f32_f64(vzip1q_f64(vreinterpretq_f64_f32(t0), vreinterpretq_f64_f32(t1)));
  b.v = vreinterpretq_f32_f64(vzip2q_f64(vreinterpretq_f64_f32(t0), vreinterpretq_f64_f32(t1)));
  c.v = vreinterpretq_f32_f64(vzip1q_f64(vreinterpretq_f64_f32(t2), vreinterpretq_f64_f32(t3)));
  d.v = vreinterpretq_f32_f64(vzip2q_f64(vreinterpretq_f64_f32(t2), vreinterpretq_f64_f32(t3)));
}

#else

struct F4 {
  float v[4];
};
template <class Op>
inline F4 lanes(F4 a, F4 b, Op op) {
  F4 r;
  for (int i = 0; i < 4; ++i) r.v[i] = op(a.v[i], b.v[i]);
  return r;
}
inline F4 mask_of(bool m0, bool m1, bool m2, bool m3) {
  const bool m[4] = {m0, m1, m2, m3};
  F4 r;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t u = m[i] ? 0xFFFFFFFFu : 0u;
    std::memcpy(&r.v[i], &u, 4);
  }
  return r;
}
inline bool lane_set(const F4& m, int i) {
  std::uint32_t u;
  std::memcpy(&u, &m.v[i], 4);
  return u != 0;
}
inline F4 splat(float a) {
  return {{a, a, a, a}};
}
inline F4 load(const float* p) {
  return {{p[0], p[1], p[2], p[3]}};
}
inline void store(float* p, F4 a) {
  std::memcpy(p, a.v, sizeof a.v);
}
inline F4 operator+(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x + y; });
}
inline F4 operator-(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x - y; });
}
inline F4 operator*(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x * y; });
}
inline F4 operator/(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x / y; });
}
inline F4 min(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x < y ? x : y; });
}
inline F4 max(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x > y ? x : y; });
}
inline F4 sqrt(F4 a) {
  return {{std::sqrt(a.v[0]), std::sqrt(a.v[1]), std::sqrt(a.v[2]), std::sqrt(a.v[3])}};
}
inline F4 gt(F4 a, F4 b) {
  return mask_of(a.v[0] > b.v[0], a.v[1] > b.v[1], a.v[2] > b.v[2], a.v[3] > b.v[3]);
}
inline F4 le(F4 a, F4 b) {
  return mask_of(a.v[0] <= b.v[0], a.v[1] <= b.v[1], a.v[2] <= b.v[2], a.v[3] <= b.v[3]);
}
inline F4 lt(F4 a, F4 b) {
  return mask_of(a.v[0] < b.v[0], a.v[1] < b.v[1], a.v[2] < b.v[2], a.v[3] < b.v[3]);
}
inline F4 select(F4 mask, F4 a, F4 b) {
  F4 r;
  for (int i = 0; i < 4; ++i) r.v[i] = lane_set(mask, i) ? a.v[i] : b.v[i];
  return r;
}
inline F4 negate_where(F4 mask, F4 a) {
  F4 r;
  for (int i = 0; i < 4; ++i) r.v[i] = lane_set(mask, i) ? -a.v[i] : a.v[i];
  return r;
}
inline int bits(F4 mask) {
  int b = 0;
  for (int i = 0; i < 4; ++i) b |= lane_set(mask, i) ? 1 << i : 0;
  return b;
}
inline void load3(const float* p, F4& x, F4& y, F4& z) {
  for (int i = 0; i < 4; ++i) {
    x.v[i] = p[3 * i];
    y.v[i] = p[3 * i + 1];
    z.v[i] = p[3 * i + 2];
  }
}
inline void store3(float* p, F4 x, F4 y, F4 z) {
  for (int i = 0; i < 4; ++i) {
    p[3 * i] = x.v[i];
    p[3 * i + 1] = y.v[i];
    p[3 * i + 2] = z.v[i];
  }
}
inline void transpose(F4& a, F4& b, F4& c, F4& d) {
  const F4 s[4] = {a, b, c, d};
  F4* out[4] = {&a, &b, &c, &d};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out[i]->v[j] = s[j].v[i];
}

#endif

}  // namespace signcom::anim::simd
