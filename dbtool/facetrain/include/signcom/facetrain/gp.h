#pragma once
// Gaussian-process regression and its baselines on dense double data (Eigen inside, not in this
// header). All methods map n x d inputs to n x K outputs; the GP ones share the kernel
// k(a, b) = s2 exp(-|a - b|^2 / (2 l^2)) + c a.b (squared exponential plus a linear part, c >= 0)
// with noise variance sn2 and one set of hyperparameters for every output.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace signcom::facetrain {

// Row-major dense matrix.
struct DenseMatrix {
  std::size_t rows = 0, cols = 0;
  std::vector<double> v;

  DenseMatrix() = default;
  DenseMatrix(std::size_t r, std::size_t c) : rows(r), cols(c), v(r * c, 0.0) {}
  double& operator()(std::size_t r, std::size_t c) { return v[r * cols + c]; }
  double operator()(std::size_t r, std::size_t c) const { return v[r * cols + c]; }
  std::span<const double> row(std::size_t r) const { return {v.data() + r * cols, cols}; }
  std::span<double> row(std::size_t r) { return {v.data() + r * cols, cols}; }
};

struct GpHyper {
  double length_scale = 1.0;
  double signal_variance = 1.0;
  double noise_variance = 0.01;
  double linear_variance = 0.0;  // c
};

double sq_exp_kernel(std::span<const double> a, std::span<const double> b, const GpHyper& h);

// Log marginal likelihood of Y (n x K, each column an independent GP output) under the kernel:
// sum over outputs of -1/2 y^T (K + sn2 I)^-1 y - 1/2 log|K + sn2 I| - n/2 log 2 pi.
double log_marginal_likelihood(const DenseMatrix& x, const DenseMatrix& y, const GpHyper& h);

// Grid search of the marginal likelihood: length scales (multiples of the median pairwise distance
// of `x`) x noise-to-signal ratios x linear-to-signal ratios (0 and multiples of 1 / mean |x|^2),
// the overall scale in closed form for each triple.
GpHyper select_hyperparameters(const DenseMatrix& x, const DenseMatrix& y, bool allow_linear = true);

// The exact GP posterior mean (and variance) from all training points: alpha = (K + sn2 I)^-1 Y.
class ExactGp {
 public:
  ExactGp();
  ~ExactGp();
  ExactGp(ExactGp&&) noexcept;
  ExactGp& operator=(ExactGp&&) noexcept;
  // False when the kernel matrix is not positive definite.
  bool fit(const DenseMatrix& x, const DenseMatrix& y, const GpHyper& h);
  DenseMatrix predict(const DenseMatrix& x) const;
  // Posterior variance of the latent function at each row of x (without the noise).
  std::vector<double> variance(const DenseMatrix& x) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SparseGpOptions {
  std::size_t max_basis = 200;      // M
  double novelty_tolerance = 1e-6;  // gamma / s2 below this: projected (reduced) update, no new basis vector
};

// Sparse online GP (Csato & Opper 2002, "Sparse on-line Gaussian processes"): the posterior is
// kept as f(x) = k(x, BV) alpha with covariance k(x, x) + k(x, BV) C k(BV, x); each example updates
// alpha and C; a novel example (projection residual gamma above the tolerance) joins the basis set
// BV; when the set exceeds M the vector with the smallest score |alpha_i|^2 / (Q_ii + C_ii) (the KL
// criterion) is removed and its contribution projected onto the others. Q = K_BV^-1 is kept
// up to date.
class SparseGp {
 public:
  SparseGp(std::size_t dim, std::size_t outputs, const GpHyper& h, const SparseGpOptions& options);
  ~SparseGp();
  SparseGp(SparseGp&&) noexcept;
  SparseGp& operator=(SparseGp&&) noexcept;

  // One example: x (dim), y (outputs).
  void add(std::span<const double> x, std::span<const double> y);
  // Removes basis vector i with the KL-optimal projection (exposed for tests).
  void remove(std::size_t i);

  std::size_t basis_count() const;
  std::size_t removed_count() const;
  // Current basis (M x dim) and alpha (M x outputs).
  DenseMatrix basis() const;
  DenseMatrix alpha() const;
  DenseMatrix predict(const DenseMatrix& x) const;
  std::vector<double> variance(const DenseMatrix& x) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// RBF interpolation (Deng et al. 2006 style cross-mapping): Gaussian RBFs with width
// `length_scale` centred on `centres` training examples chosen by farthest-point sampling; the
// weights interpolate those examples exactly (a 1e-8 ridge only for conditioning).
struct RbfModel {
  DenseMatrix centres, weights;
  double length_scale = 1.0;
  DenseMatrix predict(const DenseMatrix& x) const;
};
RbfModel fit_rbf(const DenseMatrix& x, const DenseMatrix& y, std::size_t centres, double length_scale);

// Linear least squares y = W^T [x, 1] with a ridge of `ridge` times the mean diagonal of A^T A
// (1e-8: only for conditioning).
struct LinearModel {
  DenseMatrix w;  // (d + 1) x K
  DenseMatrix predict(const DenseMatrix& x) const;
};
LinearModel fit_linear(const DenseMatrix& x, const DenseMatrix& y, double ridge = 1e-8);

// Farthest-point sampling of `count` rows (the first is row 0); indices in pick order.
std::vector<std::size_t> farthest_points(const DenseMatrix& x, std::size_t count);

}  // namespace signcom::facetrain
