#pragma once
// A minimal C3D writer for face markers: Intel processor (little-endian), INT storage (scaled
// 16-bit, POINT:SCALE > 0), no analog data. Groups POINT (USED, SCALE, RATE, DATA_START, FRAMES,
// LABELS, DESCRIPTIONS, UNITS), ANALOG (USED = 0, RATE = 0) and TRIAL (ACTUAL_START_FIELD,
// ACTUAL_END_FIELD). Invalid samples get residual word -1 and zero coordinates.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "signcom/core/motion.h"

namespace signcom::synth {

inline constexpr float kC3dScale = 0.1f;  // mm per integer step: +-3276.7 mm range

// Bytes of the C3D file; `residuals` holds one value per sample (mm, < 0 where invalid).
// Positions must lie within +-3276 mm (asserted; clamped).
std::vector<std::byte> c3d_bytes(const MarkerSet& markers, std::span<const float> residuals);

}  // namespace signcom::synth
