// GP regression, the sparse online GP of Csato & Opper, and the RBF / linear baselines (gp.h).

#include "signcom/facetrain/gp.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace signcom::facetrain {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::Map<const RowMatrix> view(const DenseMatrix& m) {
  return {m.v.data(), static_cast<Eigen::Index>(m.rows), static_cast<Eigen::Index>(m.cols)};
}

DenseMatrix to_dense(const MatrixXd& m) {
  DenseMatrix out(static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      out(static_cast<std::size_t>(r), static_cast<std::size_t>(c)) = m(r, c);
  return out;
}

// Squared distances between the rows of a and b.
MatrixXd sq_dist(const MatrixXd& a, const MatrixXd& b) {
  const VectorXd na = a.rowwise().squaredNorm(), nb = b.rowwise().squaredNorm();
  MatrixXd d = -2.0 * a * b.transpose();
  d.colwise() += na;
  d.rowwise() += nb.transpose();
  return d.cwiseMax(0.0);
}

MatrixXd kernel(const MatrixXd& a, const MatrixXd& b, double length_scale, double signal_variance) {
  const double c = -0.5 / (length_scale * length_scale);
  return (sq_dist(a, b) * c).array().exp().matrix() * signal_variance;
}

MatrixXd kernel(const MatrixXd& a, const MatrixXd& b, const GpHyper& h) {
  MatrixXd k = kernel(a, b, h.length_scale, h.signal_variance);
  if (h.linear_variance > 0.0) k += h.linear_variance * a * b.transpose();
  return k;
}

// k(x, x) for each row.
VectorXd kernel_diag(const MatrixXd& x, const GpHyper& h) {
  return (h.linear_variance * x.rowwise().squaredNorm()).array() + h.signal_variance;
}

double median_distance(const MatrixXd& x) {
  const Eigen::Index n = std::min<Eigen::Index>(x.rows(), 300);
  const Eigen::Index step = std::max<Eigen::Index>(1, x.rows() / std::max<Eigen::Index>(n, 1));
  MatrixXd s(n, x.cols());
  for (Eigen::Index i = 0; i < n; ++i) s.row(i) = x.row(std::min(i * step, x.rows() - 1));
  const MatrixXd d = sq_dist(s, s);
  std::vector<double> v;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) v.push_back(std::sqrt(d(i, j)));
  if (v.empty()) return 1.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  const double m = v[v.size() / 2];
  return m > 0.0 ? m : 1.0;
}

}  // namespace

double sq_exp_kernel(std::span<const double> a, std::span<const double> b, const GpHyper& h) {
  assert(a.size() == b.size());
  double s = 0.0, dot = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]), dot += a[i] * b[i];
  return h.signal_variance * std::exp(-0.5 * s / (h.length_scale * h.length_scale)) + h.linear_variance * dot;
}

double log_marginal_likelihood(const DenseMatrix& x, const DenseMatrix& y, const GpHyper& h) {
  const MatrixXd xm = view(x), ym = view(y);
  const auto n = static_cast<double>(x.rows), k = static_cast<double>(y.cols);
  MatrixXd a = kernel(xm, xm, h);
  a.diagonal().array() += h.noise_variance;
  const Eigen::LLT<MatrixXd> llt(a);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const double logdet = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  const double quad = (ym.array() * llt.solve(ym).array()).sum();
  return -0.5 * quad - 0.5 * k * logdet - 0.5 * n * k * std::log(2.0 * std::numbers::pi);
}

GpHyper select_hyperparameters(const DenseMatrix& x, const DenseMatrix& y, bool allow_linear) {
  const MatrixXd xm = view(x), ym = view(y);
  const double med = median_distance(xm);
  const auto n = static_cast<double>(x.rows), k = static_cast<double>(y.cols);
  const MatrixXd d2 = sq_dist(xm, xm);
  const MatrixXd dots = xm * xm.transpose();
  const double mean_sq = std::max(dots.trace() / n, 1e-12);
  GpHyper best;
  double best_ml = -std::numeric_limits<double>::infinity();
  for (double lf : {0.2, 0.3, 0.45, 0.7, 1.0, 1.5, 2.2, 3.3}) {
    const double l = lf * med;
    const MatrixXd kn = (d2 * (-0.5 / (l * l))).array().exp().matrix();
    for (double lin : {0.0, 0.03, 0.1, 0.3, 1.0}) {
      if (lin > 0.0 && !allow_linear) continue;
      MatrixXd kl = kn;
      if (lin > 0.0) kl += (lin / mean_sq) * dots;
      for (double ratio : {1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1}) {
        MatrixXd a = kl;
        a.diagonal().array() += ratio;
        const Eigen::LLT<MatrixXd> llt(a);
        if (llt.info() != Eigen::Success) continue;
        const double logdet = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
        const double quad = (ym.array() * llt.solve(ym).array()).sum();
        const double s2 = std::max(quad / (n * k), 1e-12);
        const double ml = -0.5 * n * k - 0.5 * k * (logdet + n * std::log(s2)) -
                          0.5 * n * k * std::log(2.0 * std::numbers::pi);
        if (ml > best_ml) {
          best_ml = ml;
          best = {l, s2, ratio * s2, lin / mean_sq * s2};
        }
      }
    }
  }
  return best;
}

// ---- exact GP ----

struct ExactGp::Impl {
  MatrixXd x, alpha;
  Eigen::LLT<MatrixXd> llt;
  GpHyper h;
};

ExactGp::ExactGp() : impl_(std::make_unique<Impl>()) {}
ExactGp::~ExactGp() = default;
ExactGp::ExactGp(ExactGp&&) noexcept = default;
ExactGp& ExactGp::operator=(ExactGp&&) noexcept = default;

bool ExactGp::fit(const DenseMatrix& x, const DenseMatrix& y, const GpHyper& h) {
  impl_->x = view(x);
  impl_->h = h;
  MatrixXd a = kernel(impl_->x, impl_->x, h);
  a.diagonal().array() += h.noise_variance;
  impl_->llt.compute(a);
  if (impl_->llt.info() != Eigen::Success) return false;
  impl_->alpha = impl_->llt.solve(MatrixXd(view(y)));
  return true;
}

DenseMatrix ExactGp::predict(const DenseMatrix& x) const {
  return to_dense(kernel(view(x), impl_->x, impl_->h) * impl_->alpha);
}

std::vector<double> ExactGp::variance(const DenseMatrix& x) const {
  const MatrixXd xm = view(x);
  const MatrixXd ks = kernel(xm, impl_->x, impl_->h);
  const MatrixXd v = impl_->llt.matrixL().solve(ks.transpose());
  const VectorXd kd = kernel_diag(xm, impl_->h);
  std::vector<double> out(x.rows);
  for (std::size_t i = 0; i < x.rows; ++i)
    out[i] = kd(static_cast<Eigen::Index>(i)) - v.col(static_cast<Eigen::Index>(i)).squaredNorm();
  return out;
}

// ---- sparse online GP ----

struct SparseGp::Impl {
  std::size_t dim, outputs;
  GpHyper h;
  SparseGpOptions opt;
  Eigen::Index n = 0;        // current basis size
  MatrixXd bv, alpha, c, q;  // capacity M + 1
  std::size_t removed = 0;

  VectorXd kvec(const VectorXd& x) const {
    VectorXd k(n);
    const double inv = -0.5 / (h.length_scale * h.length_scale);
    for (Eigen::Index i = 0; i < n; ++i)
      k(i) = h.signal_variance * std::exp((bv.row(i).transpose() - x).squaredNorm() * inv) +
             h.linear_variance * bv.row(i).dot(x.transpose());
    return k;
  }

  void swap_last(Eigen::Index i) {
    const Eigen::Index l = n - 1;
    if (i == l) return;
    bv.row(i).swap(bv.row(l));
    alpha.row(i).swap(alpha.row(l));
    for (MatrixXd* m : {&c, &q}) {
      m->row(i).swap(m->row(l));
      m->col(i).swap(m->col(l));
    }
  }
};

SparseGp::SparseGp(std::size_t dim, std::size_t outputs, const GpHyper& h, const SparseGpOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.dim = dim;
  s.outputs = outputs;
  s.h = h;
  s.opt = options;
  const auto cap = static_cast<Eigen::Index>(options.max_basis + 1);
  s.bv = MatrixXd::Zero(cap, static_cast<Eigen::Index>(dim));
  s.alpha = MatrixXd::Zero(cap, static_cast<Eigen::Index>(outputs));
  s.c = MatrixXd::Zero(cap, cap);
  s.q = MatrixXd::Zero(cap, cap);
}
SparseGp::~SparseGp() = default;
SparseGp::SparseGp(SparseGp&&) noexcept = default;
SparseGp& SparseGp::operator=(SparseGp&&) noexcept = default;

void SparseGp::add(std::span<const double> xs, std::span<const double> ys) {
  Impl& s = *impl_;
  assert(xs.size() == s.dim && ys.size() == s.outputs);
  const Eigen::Map<const VectorXd> x(xs.data(), static_cast<Eigen::Index>(xs.size()));
  const Eigen::Map<const VectorXd> y(ys.data(), static_cast<Eigen::Index>(ys.size()));
  const Eigen::Index n = s.n;
  const VectorXd k = s.kvec(x);
  const double kstar = s.h.signal_variance + s.h.linear_variance * x.squaredNorm();
  const auto a = s.alpha.topRows(n);
  const auto c = s.c.topLeftCorner(n, n);
  const auto q = s.q.topLeftCorner(n, n);
  const VectorXd ck = c * k;
  const VectorXd mean = a.transpose() * k;
  const double var = kstar + k.dot(ck);
  const double denom = var + s.h.noise_variance;
  const VectorXd qv = (y - mean) / denom;  // dlog p / dmean, per output
  const double r = -1.0 / denom;           // d2log p / dmean2
  const VectorXd e_hat = q * k;
  const double gamma = kstar - k.dot(e_hat);
  if (gamma < s.opt.novelty_tolerance * kstar) {
    // Not novel: the update projected onto the current basis.
    const VectorXd sv = ck + e_hat;
    s.alpha.topRows(n) += sv * qv.transpose();
    s.c.topLeftCorner(n, n) += r * sv * sv.transpose();
    return;
  }
  VectorXd sv(n + 1);
  sv.head(n) = ck;
  sv(n) = 1.0;
  VectorXd eh(n + 1);
  eh.head(n) = e_hat;
  eh(n) = -1.0;
  s.bv.row(n) = x.transpose();
  s.alpha.row(n).setZero();
  s.c.row(n).head(n + 1).setZero();
  s.c.col(n).head(n + 1).setZero();
  s.q.row(n).head(n + 1).setZero();
  s.q.col(n).head(n + 1).setZero();
  s.n = n + 1;
  s.alpha.topRows(n + 1) += sv * qv.transpose();
  s.c.topLeftCorner(n + 1, n + 1) += r * sv * sv.transpose();
  s.q.topLeftCorner(n + 1, n + 1) += (1.0 / gamma) * eh * eh.transpose();
  if (static_cast<std::size_t>(s.n) > s.opt.max_basis) {
    Eigen::Index worst = 0;
    double worst_score = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < s.n; ++i) {
      const double score = s.alpha.row(i).squaredNorm() / std::max(s.q(i, i) + s.c(i, i), 1e-300);
      if (score < worst_score) {
        worst_score = score;
        worst = i;
      }
    }
    remove(static_cast<std::size_t>(worst));
  }
}

void SparseGp::remove(std::size_t index) {
  Impl& s = *impl_;
  assert(static_cast<Eigen::Index>(index) < s.n);
  s.swap_last(static_cast<Eigen::Index>(index));
  const Eigen::Index l = s.n - 1;
  const double qs = s.q(l, l), cs = s.c(l, l);
  const VectorXd qcol = s.q.col(l).head(l), ccol = s.c.col(l).head(l);
  const Eigen::RowVectorXd as = s.alpha.row(l);
  s.alpha.topRows(l) -= (qcol / qs) * as;
  s.c.topLeftCorner(l, l) +=
      (cs / (qs * qs)) * qcol * qcol.transpose() - (qcol * ccol.transpose() + ccol * qcol.transpose()) / qs;
  s.q.topLeftCorner(l, l) -= qcol * qcol.transpose() / qs;
  s.n = l;
  ++s.removed;
}

std::size_t SparseGp::basis_count() const {
  return static_cast<std::size_t>(impl_->n);
}
std::size_t SparseGp::removed_count() const {
  return impl_->removed;
}
DenseMatrix SparseGp::basis() const {
  return to_dense(impl_->bv.topRows(impl_->n));
}
DenseMatrix SparseGp::alpha() const {
  return to_dense(impl_->alpha.topRows(impl_->n));
}

DenseMatrix SparseGp::predict(const DenseMatrix& x) const {
  const Impl& s = *impl_;
  if (s.n == 0) return DenseMatrix(x.rows, s.outputs);
  return to_dense(kernel(view(x), s.bv.topRows(s.n), s.h) * s.alpha.topRows(s.n));
}

std::vector<double> SparseGp::variance(const DenseMatrix& x) const {
  const Impl& s = *impl_;
  const MatrixXd xm = view(x);
  const VectorXd kd = kernel_diag(xm, s.h);
  std::vector<double> out(kd.data(), kd.data() + kd.size());
  if (s.n == 0) return out;
  const MatrixXd ks = kernel(xm, s.bv.topRows(s.n), s.h);
  const MatrixXd c = s.c.topLeftCorner(s.n, s.n);
  for (std::size_t i = 0; i < x.rows; ++i) {
    const VectorXd k = ks.row(static_cast<Eigen::Index>(i)).transpose();
    out[i] += k.dot(c * k);
  }
  return out;
}

// ---- baselines ----

std::vector<std::size_t> farthest_points(const DenseMatrix& x, std::size_t count) {
  std::vector<std::size_t> pick;
  if (x.rows == 0) return pick;
  count = std::min(count, x.rows);
  std::vector<double> best(x.rows, std::numeric_limits<double>::infinity());
  std::size_t next = 0;
  while (pick.size() < count) {
    pick.push_back(next);
    const auto p = x.row(next);
    double far = -1.0;
    for (std::size_t i = 0; i < x.rows; ++i) {
      const auto r = x.row(i);
      double d = 0.0;
      for (std::size_t j = 0; j < x.cols; ++j) d += (r[j] - p[j]) * (r[j] - p[j]);
      best[i] = std::min(best[i], d);
      if (best[i] > far) {
        far = best[i];
        next = i;
      }
    }
  }
  return pick;
}

RbfModel fit_rbf(const DenseMatrix& x, const DenseMatrix& y, std::size_t centres, double length_scale) {
  const std::vector<std::size_t> pick = farthest_points(x, centres);
  RbfModel m;
  m.length_scale = length_scale;
  m.centres = DenseMatrix(pick.size(), x.cols);
  DenseMatrix yc(pick.size(), y.cols);
  for (std::size_t i = 0; i < pick.size(); ++i) {
    std::copy_n(x.row(pick[i]).begin(), x.cols, m.centres.row(i).begin());
    std::copy_n(y.row(pick[i]).begin(), y.cols, yc.row(i).begin());
  }
  const MatrixXd c = view(m.centres);
  MatrixXd phi = kernel(c, c, length_scale, 1.0);
  phi.diagonal().array() += 1e-8;
  m.weights = to_dense(phi.ldlt().solve(MatrixXd(view(yc))));
  return m;
}

DenseMatrix RbfModel::predict(const DenseMatrix& x) const {
  return to_dense(kernel(view(x), MatrixXd(view(centres)), length_scale, 1.0) * MatrixXd(view(weights)));
}

LinearModel fit_linear(const DenseMatrix& x, const DenseMatrix& y, double ridge) {
  MatrixXd a(static_cast<Eigen::Index>(x.rows), static_cast<Eigen::Index>(x.cols + 1));
  a.leftCols(static_cast<Eigen::Index>(x.cols)) = view(x);
  a.col(static_cast<Eigen::Index>(x.cols)).setOnes();
  MatrixXd ata = a.transpose() * a;
  ata.diagonal().array() += ridge * std::max(ata.trace() / static_cast<double>(ata.rows()), 1e-12);
  LinearModel m;
  m.w = to_dense(ata.ldlt().solve(a.transpose() * MatrixXd(view(y))));
  return m;
}

DenseMatrix LinearModel::predict(const DenseMatrix& x) const {
  const MatrixXd wm = view(w);
  const auto d = static_cast<Eigen::Index>(x.cols);
  MatrixXd out = MatrixXd(view(x)) * wm.topRows(d);
  out.rowwise() += wm.row(d);
  return to_dense(out);
}

}  // namespace signcom::facetrain
