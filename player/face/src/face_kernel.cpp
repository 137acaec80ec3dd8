// The GP kernel sum (see gp_kernel.h). Compiled at -O3 (CMakeLists): every inner loop runs over
// contiguous floats with no reduction, so GCC vectorises them at the target's vector width.

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>

#include "signcom/face/gp_kernel.h"

namespace signcom::face {
namespace {

constexpr std::size_t kPad = 16;

std::size_t padded(std::size_t n) {
  return (n + kPad - 1) / kPad * kPad;
}

// exp(v) for v <= 0 (values below -87 give about 1.6e-38): v = n ln 2 + r with |r| <= ln2 / 2,
// exp(r) by its degree-6 Taylor polynomial (relative error below 2e-7), 2^n from the exponent
// bits. Branch-free so loops calling it vectorise.
inline float exp_nonpositive(float v) {
  v = std::max(v, -87.0f);
  const float t = v * 1.44269504088896341f;
  const int n = static_cast<int>(t - 0.5f);  // round to nearest for t <= 0
  const float fn = static_cast<float>(n);
  const float r = (v - fn * 0.693145751953125f) - fn * 1.428606765330187e-06f;
  float p = 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const float scale = std::bit_cast<float>(static_cast<std::uint32_t>(n + 127) << 23);
  return p * scale;
}

// The kernel sum over padded arrays. On x86-64 GCC builds an AVX2+FMA clone next to the baseline
// (SSE2) one and picks at load time (ifunc); elsewhere one build at the target's width.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SIGNCOM_FACE_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SIGNCOM_FACE_CLONES
#endif

SIGNCOM_FACE_CLONES
void kernel_sum(const float* __restrict x, std::size_t d, const float* __restrict bt, std::size_t mp,
                const float* __restrict al, std::size_t kp, float c, float sv, float* __restrict dist,
                float* __restrict acc) {
  for (std::size_t i = 0; i < mp; ++i) dist[i] = 0.0f;
  for (std::size_t j = 0; j < d; ++j) {
    const float xj = x[j];
    const float* __restrict row = bt + j * mp;
    for (std::size_t i = 0; i < mp; ++i) {
      const float e = row[i] - xj;
      dist[i] += e * e;
    }
  }
  for (std::size_t i = 0; i < mp; ++i) dist[i] = sv * exp_nonpositive(c * dist[i]);
  for (std::size_t q = 0; q < kp; ++q) acc[q] = 0.0f;
  for (std::size_t i = 0; i < mp; ++i) {
    const float ki = dist[i];
    const float* __restrict arow = al + i * kp;
    for (std::size_t q = 0; q < kp; ++q) acc[q] += ki * arow[q];
  }
}

}  // namespace

GpBasis::GpBasis(std::span<const float> basis, std::span<const float> alpha, std::size_t m, std::size_t d,
                 std::size_t k, const KernelParams& kernel)
    : m_(m), d_(d), k_(k), mp_(padded(m)), kp_(padded(k)) {
  assert(basis.size() == m * d && alpha.size() == m * k);
  neg_half_inv_l2_ = -0.5f / (kernel.length_scale * kernel.length_scale);
  signal_variance_ = kernel.signal_variance;
  basis_t_.assign(d * mp_, 0.0f);
  alpha_.assign(mp_ * kp_, 0.0f);  // padded rows are zero: their kernel values add nothing
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = 0; j < d; ++j) basis_t_[j * mp_ + i] = basis[i * d + j];
    for (std::size_t c = 0; c < k; ++c) alpha_[i * kp_ + c] = alpha[i * k + c];
  }
}

void GpBasis::predict(std::span<const float> x, std::span<float> scratch, std::span<float> out) const {
  assert(x.size() == d_ && scratch.size() >= mp_ + kp_ && out.size() >= k_);
  float* dist = scratch.data();
  float* acc = scratch.data() + mp_;
  kernel_sum(x.data(), d_, basis_t_.data(), mp_, alpha_.data(), kp_, neg_half_inv_l2_, signal_variance_, dist,
             acc);
  for (std::size_t q = 0; q < k_; ++q) out[q] = acc[q];
}

void linear_accumulate(std::span<const float> x, std::span<const float> w, std::size_t k,
                       std::span<float> out) {
  const std::size_t d = x.size();
  assert(w.size() == (d + 1) * k && out.size() >= k);
  float* __restrict o = out.data();
  const float* __restrict wp = w.data();
  for (std::size_t j = 0; j < d; ++j) {
    const float xj = x[j];
    const float* __restrict row = wp + j * k;
    for (std::size_t q = 0; q < k; ++q) o[q] += xj * row[q];
  }
  const float* __restrict bias = wp + d * k;
  for (std::size_t q = 0; q < k; ++q) o[q] += bias[q];
}

void gp_predict_scalar(std::span<const float> basis, std::span<const float> alpha, std::size_t m,
                       std::size_t d, std::size_t k, const KernelParams& kernel, std::span<const float> x,
                       std::span<float> out) {
  assert(basis.size() == m * d && alpha.size() == m * k && x.size() == d && out.size() >= k);
  const float inv = 1.0f / (2.0f * kernel.length_scale * kernel.length_scale);
  for (std::size_t q = 0; q < k; ++q) out[q] = 0.0f;
  for (std::size_t i = 0; i < m; ++i) {
    float s = 0.0f;
    for (std::size_t j = 0; j < d; ++j) {
      const float e = x[j] - basis[i * d + j];
      s += e * e;
    }
    const float ki = kernel.signal_variance * std::exp(-s * inv);
    for (std::size_t q = 0; q < k; ++q) out[q] += ki * alpha[i * k + q];
  }
}

}  // namespace signcom::face
