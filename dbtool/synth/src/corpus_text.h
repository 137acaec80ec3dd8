#pragma once
// Compact text writers of the corpus: BVH with 3 decimals (the corpus's size budget) and the
// blendshape weights CSV. Fixed formatting through std::to_chars: byte-identical for equal input.

#include <span>
#include <string>

#include "signcom/core/motion.h"

namespace signcom::synth {

// BVH with "Xposition Yposition Zposition" on joints with animated translation and
// "Zrotation Xrotation Yrotation" on every joint (q = Rz * Rx * Ry), values in degrees with at most
// 3 decimals (trailing zeros dropped). Joints must be stored depth first (as the signer skeleton is).
std::string corpus_bvh_text(const Motion& motion);

// "frame,time,<52 ARKit names>" then one row per frame, weights with 3 decimals.
std::string corpus_weights_csv(std::span<const float> weights, std::uint32_t frames, double rate);

// Appends `v` with at most `decimals` decimals, trailing zeros and "-0" removed.
void append_compact(std::string& out, double v, int decimals);

}  // namespace signcom::synth
