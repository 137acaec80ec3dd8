#pragma once
// Tolerances of the pack tests, built on the codec's (tests/support/tolerances.h).

#include <algorithm>
#include <cmath>

#include "tolerances.h"

namespace signcom::test {

// Rotation angle bound for a joint the packer quantised with `precision` (from
// packer::rotation_precision_from_skeleton): the encoder's scale is
// clamp(round(max_scale * precision), 63, max_scale) (63 = packer::kMinRotationScale,
// max_scale = 2^(bits-1) - 1) and the codec's bound is 4 / scale (tolerances.h).
inline float pack_rotation_angle(int bits, float precision) {
  const int max_scale = (1 << (bits - 1)) - 1;
  const long scale =
      std::clamp(std::lround(static_cast<float>(max_scale) * precision), 63L, static_cast<long>(max_scale));
  return codec_rotation_angle(bits) * static_cast<float>(max_scale) / static_cast<float>(scale);
}

}  // namespace signcom::test
