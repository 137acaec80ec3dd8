// Writes a small exact-GP problem and our predictions as JSON on stdout, for
// tests/python/face_exact_gp.py to check against scikit-learn's GaussianProcessRegressor.

#include <cmath>
#include <cstdio>
#include <random>

#include "signcom/facetrain/gp.h"

namespace {

void print_matrix(const char* name, const signcom::facetrain::DenseMatrix& m) {
  std::printf("\"%s\": [", name);
  for (std::size_t r = 0; r < m.rows; ++r) {
    std::printf("%s[", r ? "," : "");
    for (std::size_t c = 0; c < m.cols; ++c) std::printf("%s%.17g", c ? "," : "", m(r, c));
    std::printf("]");
  }
  std::printf("],\n");
}

}  // namespace

int main() {
  using namespace signcom::facetrain;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::normal_distribution<double> g(0.0, 0.05);
  const std::size_t n = 30, nt = 12, d = 4, k = 3;
  DenseMatrix x(n, d), y(n, k), xt(nt, d);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < d; ++j) x(i, j) = u(rng);
    y(i, 0) = std::sin(x(i, 0)) + x(i, 1) * x(i, 2) + g(rng);
    y(i, 1) = std::cos(2.0 * x(i, 3)) + g(rng);
    y(i, 2) = x(i, 0) - x(i, 3) + g(rng);
  }
  for (std::size_t i = 0; i < nt; ++i)
    for (std::size_t j = 0; j < d; ++j) xt(i, j) = u(rng);
  const GpHyper h{0.85, 1.7, 0.003};
  ExactGp gp;
  if (!gp.fit(x, y, h)) return 1;
  const DenseMatrix mean = gp.predict(xt);
  const std::vector<double> var = gp.variance(xt);
  std::printf("{\n\"length_scale\": %.17g, \"signal_variance\": %.17g, \"noise_variance\": %.17g,\n",
              h.length_scale, h.signal_variance, h.noise_variance);
  print_matrix("x", x);
  print_matrix("y", y);
  print_matrix("x_test", xt);
  print_matrix("mean", mean);
  std::printf("\"variance\": [");
  for (std::size_t i = 0; i < var.size(); ++i) std::printf("%s%.17g", i ? "," : "", var[i]);
  std::printf("],\n\"log_marginal_likelihood\": %.17g\n}\n", log_marginal_likelihood(x, y, h));
  return 0;
}
