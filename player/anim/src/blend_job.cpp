#include "signcom/anim/blend_job.h"

#include <algorithm>

#include "quat4.h"

namespace signcom::anim {
namespace {

// Algorithm 1 for joints [j, j + 4) of spans that hold at least j + 4 entries.
void blend4(const BlendLayerJob& job, const glm::quat* layer_rot, const glm::vec3* layer_trans,
            const float* weights, glm::quat* rot, glm::vec3* trans, float* acc, float* rem) {
  using namespace simd;
  const F4 zero = splat(0.0f);
  const F4 w = load(weights) * splat(job.weight_scale);
  const F4 r = load(rem);
  const F4 take = min(max(w, zero), splat(1.0f)) * r;
  const F4 active = gt(take, zero);
  if (bits(active) == 0) return;
  const F4 a = load(acc);
  const F4 total = a + take;
  const F4 first = le(a, zero);
  const F4 f = take / total;
  const Q4 q = load_quats(rot), lq = load_quats(layer_rot);
  // The joints this layer reaches first take its rotation as is; only the others slerp.
  const int slerped = bits(active) & ~bits(first);
  const Q4 blended = slerped == 0 ? lq : select(first, lq, slerp(q, lq, f));
  store_quats(select(active, blended, q), rot);
  const V4 v = load_vecs(trans), lv = load_vecs(layer_trans);
  const V4 moved{v.x + (lv.x - v.x) * f, v.y + (lv.y - v.y) * f, v.z + (lv.z - v.z) * f};
  store_vecs(select(active, select(first, lv, moved), v), trans);
  store(acc, select(active, total, a));
  store(rem, select(active, max(r - take, zero), r));
}

}  // namespace

bool BlendLayerJob::Validate() const {
  const std::size_t n = rotations.size();
  return n != 0 && layer_rotations.size() == n && layer_translations.size() == n &&
         layer_weights.size() == n && translations.size() == n && accumulated.size() == n &&
         remaining.size() == n;
}

bool BlendLayerJob::Run() const {
  if (!Validate()) return false;
  const std::size_t n = rotations.size();
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4)
    blend4(*this, &layer_rotations[j], &layer_translations[j], &layer_weights[j], &rotations[j],
           &translations[j], &accumulated[j], &remaining[j]);
  if (j == n) return true;
  // The last joints through four-lane scratch; the lanes past the end take no weight.
  glm::quat lr[4], r[4];
  glm::vec3 lt[4], t[4];
  float w[4] = {0, 0, 0, 0}, acc[4] = {0, 0, 0, 0}, rem[4] = {1, 1, 1, 1};
  const std::size_t k = n - j;
  std::copy_n(&layer_rotations[j], k, lr);
  std::copy_n(&layer_translations[j], k, lt);
  std::copy_n(&layer_weights[j], k, w);
  std::copy_n(&rotations[j], k, r);
  std::copy_n(&translations[j], k, t);
  std::copy_n(&accumulated[j], k, acc);
  std::copy_n(&remaining[j], k, rem);
  blend4(*this, lr, lt, w, r, t, acc, rem);
  std::copy_n(r, k, &rotations[j]);
  std::copy_n(t, k, &translations[j]);
  std::copy_n(acc, k, &accumulated[j]);
  std::copy_n(rem, k, &remaining[j]);
  return true;
}

void reset_accumulation(std::span<float> accumulated, std::span<float> remaining) {
  std::fill(accumulated.begin(), accumulated.end(), 0.0f);
  std::fill(remaining.begin(), remaining.end(), 1.0f);
}

}  // namespace signcom::anim
