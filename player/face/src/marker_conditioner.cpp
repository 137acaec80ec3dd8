// Marker conditioning (see marker_conditioner.h): reference, rigid fit, swaps, fills.

#include "signcom/face/marker_conditioner.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace signcom::face {
namespace {

// Eigenvector of the largest eigenvalue of a symmetric 4x4 matrix (cyclic Jacobi, double).
void largest_eigenvector4(double a[4][4], double out[4]) {
  double v[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int sweep = 0; sweep < 12; ++sweep) {
    double off = 0.0, diag = 0.0;
    for (int p = 0; p < 4; ++p) {
      diag += a[p][p] * a[p][p];
      for (int q = p + 1; q < 4; ++q) off += a[p][q] * a[p][q];
    }
    if (off <= 1e-24 * diag || off == 0.0) break;
    for (int p = 0; p < 3; ++p)
      for (int q = p + 1; q < 4; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0.0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 4; ++k) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 4; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 4; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (a[i][i] > a[best][best]) best = i;
  for (int k = 0; k < 4; ++k) out[k] = v[k][best];
}

glm::mat3 rotation_matrix(const double q[4]) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  // Column-major glm: m[col][row].
  glm::mat3 m;
  m[0][0] = static_cast<float>(1 - 2 * (y * y + z * z));
  m[0][1] = static_cast<float>(2 * (x * y + w * z));
  m[0][2] = static_cast<float>(2 * (x * z - w * y));
  m[1][0] = static_cast<float>(2 * (x * y - w * z));
  m[1][1] = static_cast<float>(1 - 2 * (x * x + z * z));
  m[1][2] = static_cast<float>(2 * (y * z + w * x));
  m[2][0] = static_cast<float>(2 * (x * z + w * y));
  m[2][1] = static_cast<float>(2 * (y * z - w * x));
  m[2][2] = static_cast<float>(1 - 2 * (x * x + y * y));
  return m;
}

float dist2(const glm::vec3& a, const glm::vec3& b) {
  const glm::vec3 d = a - b;
  return glm::dot(d, d);
}

}  // namespace

void horn_rotation(const double s[9], double q[4]) {
  const double sxx = s[0], sxy = s[1], sxz = s[2], syx = s[3], syy = s[4], syz = s[5], szx = s[6], szy = s[7],
               szz = s[8];
  double n[4][4] = {{sxx + syy + szz, syz - szy, szx - sxz, sxy - syx},
                    {syz - szy, sxx - syy - szz, sxy + syx, szx + sxz},
                    {szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy},
                    {sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz}};
  largest_eigenvector4(n, q);
  if (q[0] < 0.0)
    for (int i = 0; i < 4; ++i) q[i] = -q[i];
}

MarkerConditioner::MarkerConditioner(std::span<const float> marker_template,
                                     std::span<const float> fit_weights, std::uint32_t reference,
                                     ConditioningParams params)
    : reference_(reference), params_(params) {
  assert(marker_template.size() % 3 == 0 && marker_template.size() >= 6);
  const std::size_t n = marker_template.size() / 3;
  assert(reference < n && (fit_weights.empty() || fit_weights.size() == n));
  weights_.assign(n, 1.0f);
  if (!fit_weights.empty()) std::copy(fit_weights.begin(), fit_weights.end(), weights_.begin());
  template_.resize(n);
  for (std::size_t m = 0; m < n; ++m)
    template_[m] = {marker_template[3 * m], marker_template[3 * m + 1], marker_template[3 * m + 2]};
  params_.swap_neighbours =
      std::min<std::uint32_t>(params_.swap_neighbours, static_cast<std::uint32_t>(n - 2));
  const std::size_t s = params_.swap_neighbours;
  neighbours_.assign(n * s, 0);
  std::vector<std::pair<float, std::uint32_t>> order;
  for (std::size_t m = 0; m < n; ++m) {
    order.clear();
    for (std::size_t o = 0; o < n; ++o)
      if (o != m && o != reference_)
        order.emplace_back(dist2(template_[m], template_[o]), static_cast<std::uint32_t>(o));
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(s), order.end());
    for (std::size_t k = 0; k < s; ++k) neighbours_[m * s + k] = order[k].second;
  }
  previous_ = template_;
  relative_.resize(n);
  aligned_.resize(n);
  valid_.resize(n);
  swapped_.resize(n);
}

void MarkerConditioner::reset() {
  previous_ = template_;
  has_previous_ = false;
}

ConditionStatus MarkerConditioner::condition(std::span<const glm::vec3> markers,
                                             std::span<const std::uint8_t> valid, std::span<float> features) {
  const std::size_t n = template_.size();
  assert(markers.size() == n && (valid.empty() || valid.size() == n) && features.size() == feature_dim());
  ConditionStatus st;
  std::size_t others = 0;
  for (std::size_t m = 0; m < n; ++m) {
    valid_[m] = (valid.empty() || valid[m]) && std::isfinite(markers[m].x) && std::isfinite(markers[m].y) &&
                std::isfinite(markers[m].z);
    if (valid_[m] && m != reference_) ++others;
  }
  if (others < 3) {
    st.held = true;
    st.filled = static_cast<std::uint32_t>(n - 1);
  } else {
    // Translation: the reference marker, or the rigid fit's when it is missing.
    glm::vec3 origin = markers[reference_];
    glm::vec3 pc(0.0f), qc(0.0f);
    if (!valid_[reference_]) {
      st.reference_fitted = true;
      float wsum = 0.0f;
      for (std::size_t m = 0; m < n; ++m)
        if (valid_[m]) pc += weights_[m] * template_[m], qc += weights_[m] * markers[m], wsum += weights_[m];
      wsum = std::max(wsum, 1e-20f);
      pc /= wsum;
      qc /= wsum;
    }
    for (std::size_t m = 0; m < n; ++m) relative_[m] = markers[m] - (valid_[reference_] ? origin : qc);
    // Two passes: fit, fix swaps against the previous frame, fit again when any were fixed.
    for (int pass = 0; pass < 2; ++pass) {
      double s[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      for (std::size_t m = 0; m < n; ++m) {
        if (!valid_[m] || m == reference_) continue;
        const glm::vec3 p = weights_[m] * (template_[m] - pc), q = relative_[m];
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) s[3 * a + b] += static_cast<double>(p[a]) * static_cast<double>(q[b]);
      }
      double quat[4];
      horn_rotation(s, quat);
      const glm::mat3 r = rotation_matrix(quat);
      const glm::mat3 rt = glm::transpose(r);
      // With a fitted reference: q - qc = R (p - pc), so the reference (p = 0) lies at qc - R pc.
      const glm::vec3 shift = st.reference_fitted ? -(r * pc) : glm::vec3(0.0f);
      for (std::size_t m = 0; m < n; ++m) aligned_[m] = rt * (relative_[m] - shift);
      aligned_[reference_] = glm::vec3(0.0f);
      if (pass == 1 || params_.swap_neighbours == 0 || !has_previous_) break;
      std::fill(swapped_.begin(), swapped_.end(), std::uint8_t{0});
      const std::size_t sn = params_.swap_neighbours;
      const float ratio2 = params_.swap_ratio * params_.swap_ratio;
      std::uint32_t fixed = 0;
      for (std::size_t m = 0; m < n; ++m) {
        if (m == reference_ || !valid_[m] || swapped_[m]) continue;
        for (std::size_t k = 0; k < sn; ++k) {
          const std::uint32_t o = neighbours_[m * sn + k];
          if (swapped_[o]) continue;
          if (!valid_[o]) {
            // The neighbour is missing: marker m alone may carry the neighbour's label.
            if (dist2(aligned_[m], previous_[o]) < ratio2 * dist2(aligned_[m], previous_[m])) {
              relative_[o] = relative_[m];
              aligned_[o] = aligned_[m];
              valid_[o] = 1;
              valid_[m] = 0;
              swapped_[m] = swapped_[o] = 1;
              ++fixed;
              break;
            }
            continue;
          }
          const float keep = dist2(aligned_[m], previous_[m]) + dist2(aligned_[o], previous_[o]);
          const float exch = dist2(aligned_[m], previous_[o]) + dist2(aligned_[o], previous_[m]);
          if (exch < ratio2 * keep) {
            std::swap(relative_[m], relative_[o]);
            std::swap(aligned_[m], aligned_[o]);
            swapped_[m] = swapped_[o] = 1;
            ++fixed;
            break;
          }
        }
      }
      st.swaps_fixed = fixed;
      if (fixed == 0) break;
    }
    for (std::size_t m = 0; m < n; ++m) {
      if (m == reference_) continue;
      if (valid_[m]) {
        previous_[m] = aligned_[m];
      } else {
        ++st.filled;  // previous_[m] keeps the last conditioned position (or the template's)
      }
    }
    has_previous_ = true;
  }
  std::size_t j = 0;
  for (std::size_t m = 0; m < n; ++m) {
    if (m == reference_) continue;
    features[j++] = previous_[m].x;
    features[j++] = previous_[m].y;
    features[j++] = previous_[m].z;
  }
  return st;
}

}  // namespace signcom::face
