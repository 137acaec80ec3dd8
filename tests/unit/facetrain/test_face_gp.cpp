// GP math on small problems: the online sparse GP against the batch posterior, the KL deletion,
// the marginal likelihood, and the baselines' defining properties.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "signcom/facetrain/gp.h"
#include "tolerances.h"

namespace signcom::facetrain {
namespace {

struct Problem {
  DenseMatrix x, y, xt;
};

// y = (sin(2 x0) + 0.5 x1^2, cos(x0 + x2)) + noise on points in [-2, 2]^3.
Problem make_problem(std::size_t n, std::size_t nt, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::normal_distribution<double> g(0.0, noise);
  Problem p{DenseMatrix(n, 3), DenseMatrix(n, 2), DenseMatrix(nt, 3)};
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < 3; ++j) p.x(i, j) = u(rng);
    p.y(i, 0) = std::sin(2.0 * p.x(i, 0)) + 0.5 * p.x(i, 1) * p.x(i, 1) + g(rng);
    p.y(i, 1) = std::cos(p.x(i, 0) + p.x(i, 2)) + g(rng);
  }
  for (std::size_t i = 0; i < nt; ++i)
    for (std::size_t j = 0; j < 3; ++j) p.xt(i, j) = u(rng);
  return p;
}

double rms_diff(const DenseMatrix& a, const DenseMatrix& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.v.size(); ++i) s += (a.v[i] - b.v[i]) * (a.v[i] - b.v[i]);
  return std::sqrt(s / static_cast<double>(a.v.size()));
}

TEST(FaceGp, OnlineUpdatesWithoutDeletionEqualTheBatchPosterior) {
  const Problem p = make_problem(40, 25, 0.05, 3);
  const GpHyper h{0.9, 1.3, 0.01};
  ExactGp exact;
  ASSERT_TRUE(exact.fit(p.x, p.y, h));
  SparseGp online(3, 2, h, {.max_basis = 100, .novelty_tolerance = 0.0});
  for (std::size_t i = 0; i < p.x.rows; ++i) online.add(p.x.row(i), p.y.row(i));
  EXPECT_EQ(online.basis_count(), 40u);
  const DenseMatrix a = exact.predict(p.xt), b = online.predict(p.xt);
  for (std::size_t i = 0; i < a.v.size(); ++i) EXPECT_NEAR(a.v[i], b.v[i], test::kFaceGpBatchEquality);
  const std::vector<double> va = exact.variance(p.xt), vb = online.variance(p.xt);
  for (std::size_t i = 0; i < va.size(); ++i) EXPECT_NEAR(va[i], vb[i], test::kFaceGpBatchEquality);
}

TEST(FaceGp, ProjectedUpdatesKeepTheBasisAndStayClose) {
  // Duplicated inputs are not novel: the second copy updates alpha and C without a new vector.
  const Problem p = make_problem(30, 20, 0.05, 5);
  const GpHyper h{1.0, 1.0, 0.02};
  SparseGp online(3, 2, h, {.max_basis = 100, .novelty_tolerance = 1e-6});
  for (int rep = 0; rep < 2; ++rep)
    for (std::size_t i = 0; i < p.x.rows; ++i) online.add(p.x.row(i), p.y.row(i));
  EXPECT_EQ(online.basis_count(), 30u);
  DenseMatrix x2(60, 3), y2(60, 2);
  for (std::size_t i = 0; i < 60; ++i) {
    std::copy_n(p.x.row(i % 30).begin(), 3, x2.row(i).begin());
    std::copy_n(p.y.row(i % 30).begin(), 2, y2.row(i).begin());
  }
  ExactGp exact;
  ASSERT_TRUE(exact.fit(x2, y2, h));
  EXPECT_LT(rms_diff(exact.predict(p.xt), online.predict(p.xt)), test::kFaceGpBatchEquality * 10);
}

TEST(FaceGp, KlDeletionKeepsPredictionsClose) {
  const Problem p = make_problem(300, 100, 0.05, 7);
  const GpHyper h{1.2, 1.0, 0.0025};
  SparseGp full(3, 2, h, {.max_basis = 300});
  SparseGp small(3, 2, h, {.max_basis = 150});
  for (std::size_t i = 0; i < p.x.rows; ++i) {
    full.add(p.x.row(i), p.y.row(i));
    small.add(p.x.row(i), p.y.row(i));
  }
  EXPECT_LE(small.basis_count(), 150u);
  EXPECT_GT(small.removed_count(), 0u);
  const DenseMatrix a = full.predict(p.xt), b = small.predict(p.xt);
  // Half the basis: predictions within 1% of the outputs' range (about 3); measured 0.013 (0.09
  // with 60 vectors, 0.13 with 30: this function of 3 inputs needs about 150).
  EXPECT_LT(rms_diff(a, b), 0.03);
  // Removing one more vector by the KL projection moves predictions much less than dropping it.
  SparseGp one = std::move(small);
  const DenseMatrix before = one.predict(p.xt);
  one.remove(0);
  EXPECT_LT(rms_diff(before, one.predict(p.xt)), 0.05);
}

TEST(FaceGp, LogMarginalLikelihoodPrefersTheTrueNoise) {
  const Problem p = make_problem(120, 1, 0.1, 11);
  const double near = log_marginal_likelihood(p.x, p.y, {1.0, 1.0, 0.01});
  const double tiny = log_marginal_likelihood(p.x, p.y, {1.0, 1.0, 1e-6});
  const double huge = log_marginal_likelihood(p.x, p.y, {1.0, 1.0, 1.0});
  EXPECT_GT(near, tiny);
  EXPECT_GT(near, huge);
  const GpHyper h = select_hyperparameters(p.x, p.y);
  EXPECT_GT(h.noise_variance, 1e-4);
  EXPECT_LT(h.noise_variance, 0.1);
  EXPECT_GE(log_marginal_likelihood(p.x, p.y, h), near - 5.0);
}

TEST(FaceGp, RbfInterpolatesItsCentresAndLinearFitsALinearMap) {
  const Problem p = make_problem(50, 1, 0.1, 13);
  const RbfModel rbf = fit_rbf(p.x, p.y, 50, 0.8);
  const DenseMatrix at = rbf.predict(p.x);
  EXPECT_LT(rms_diff(at, p.y), 1e-5);
  DenseMatrix ylin(50, 2);
  for (std::size_t i = 0; i < 50; ++i) {
    ylin(i, 0) = 2.0 * p.x(i, 0) - p.x(i, 2) + 0.5;
    ylin(i, 1) = -p.x(i, 1) + 3.0;
  }
  const LinearModel lin = fit_linear(p.x, ylin);
  EXPECT_LT(rms_diff(lin.predict(p.x), ylin), 1e-6);
  EXPECT_EQ(farthest_points(p.x, 10).size(), 10u);
}

}  // namespace
}  // namespace signcom::facetrain
