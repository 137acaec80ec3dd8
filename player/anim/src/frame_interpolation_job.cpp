#include "signcom/anim/frame_interpolation_job.h"

#include <algorithm>
#include <cassert>

#include "quat4.h"

namespace signcom::anim {
namespace {

// slerp(a, b, t) normalised: the polynomial slerp leaves its length within a few 1e-7 of 1, and one
// square root per four joints keeps the result unit to float rounding.
simd::Q4 slerp_unit(const simd::Q4& a, const simd::Q4& b, simd::F4 t) {
  using namespace simd;
  const Q4 r = slerp(a, b, t);
  const F4 inv = splat(1.0f) / sqrt(dot(r, r));
  return {r.x * inv, r.y * inv, r.z * inv, r.w * inv};
}

}  // namespace

bool FrameInterpolationJob::Validate() const {
  return rotations0.size() == joints.size() && rotations1.size() == joints.size() &&
         translations0.size() == translated_joints.size() &&
         translations1.size() == translated_joints.size() && t >= 0.0f && t <= 1.0f;
}

bool FrameInterpolationJob::Run() const {
  if (!Validate()) return false;
  const std::size_t n = joints.size();
  assert(std::all_of(joints.begin(), joints.end(), [&](std::uint16_t j) { return j < rotations.size(); }));
  assert(std::all_of(translated_joints.begin(), translated_joints.end(),
                     [&](std::uint16_t j) { return j < translations.size(); }));
  if (t == 0.0f) {
    for (std::size_t k = 0; k < n; ++k) rotations[joints[k]] = rotations0[k];
    for (std::size_t k = 0; k < translated_joints.size(); ++k)
      translations[translated_joints[k]] = translations0[k];
    return true;
  }
  const simd::F4 t4 = simd::splat(t);
  const glm::quat* a = rotations0.data();
  const glm::quat* b = rotations1.data();
  glm::quat* out = rotations.data();
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const simd::Q4 q = slerp_unit(simd::load_quats(a + k), simd::load_quats(b + k), t4);
    simd::store_quats(q, &out[joints[k]], &out[joints[k + 1]], &out[joints[k + 2]], &out[joints[k + 3]]);
  }
  if (k < n) {
    // The last one to three joints: their lanes repeat the last joint, written last.
    const std::size_t last = n - 1, k1 = std::min(k + 1, last), k2 = std::min(k + 2, last);
    const simd::Q4 q = slerp_unit(simd::load_quats(a + k, a + k1, a + k2, a + last),
                                  simd::load_quats(b + k, b + k1, b + k2, b + last), t4);
    simd::store_quats(q, &out[joints[k]], &out[joints[k1]], &out[joints[k2]], &out[joints[last]]);
  }
  for (std::size_t m = 0; m < translated_joints.size(); ++m)
    translations[translated_joints[m]] = translations0[m] + (translations1[m] - translations0[m]) * t;
  return true;
}

}  // namespace signcom::anim
