#pragma once
// The per-frame GP sum f(x) = sum_i k(x, b_i) alpha_i with the squared-exponential kernel, laid out
// for the compiler's vectoriser: the basis stored transposed (d rows of M floats, M padded to a
// multiple of 16), alpha as M rows of K floats (K padded to a multiple of 16), and a branch-free
// exp. About M x (3 d + K) float operations; nothing allocated per call.

#include <cstddef>
#include <span>
#include <vector>

#include "signcom/face/face_model.h"

namespace signcom::face {

class GpBasis {
 public:
  GpBasis() = default;
  // `basis`: M x d row-major, `alpha`: M x K row-major (sizes asserted).
  GpBasis(std::span<const float> basis, std::span<const float> alpha, std::size_t m, std::size_t d,
          std::size_t k, const KernelParams& kernel);

  std::size_t basis_count() const { return m_; }
  std::size_t feature_dim() const { return d_; }
  std::size_t output_count() const { return k_; }
  // Floats of scratch that predict() needs.
  std::size_t scratch_size() const { return mp_ + kp_; }

  // out[k] = sum_i k(x, b_i) alpha[i][k] for k < K. `x`: d floats; `scratch`: scratch_size().
  void predict(std::span<const float> x, std::span<float> scratch, std::span<float> out) const;

 private:
  std::size_t m_ = 0, d_ = 0, k_ = 0, mp_ = 0, kp_ = 0;
  float neg_half_inv_l2_ = -0.5f, signal_variance_ = 1.0f;
  std::vector<float> basis_t_;  // d x mp_
  std::vector<float> alpha_;    // mp_ x kp_
};

// out[k] += [x, 1] W for k < K: `w` is (d + 1) x K row-major (d = x.size()). Vectorised over K.
void linear_accumulate(std::span<const float> x, std::span<const float> w, std::size_t k,
                       std::span<float> out);

// The plain scalar loop over the row-major basis with std::exp, for the benchmark and tests.
void gp_predict_scalar(std::span<const float> basis, std::span<const float> alpha, std::size_t m,
                       std::size_t d, std::size_t k, const KernelParams& kernel, std::span<const float> x,
                       std::span<float> out);

}  // namespace signcom::face
