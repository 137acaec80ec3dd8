#pragma once
// From a loaded corpus to the packer's input: face markers put on each take's BVH frame grid, the
// semantic index serialised, the quantisation chosen (manifest defaults, command-line overrides).

#include <cstdint>
#include <optional>
#include <vector>

#include "signcom/core/motion.h"
#include "signcom/corpus/corpus.h"
#include "signcom/packer/pack_writer.h"

namespace signcom::tool {

struct QuantisationOverrides {
  std::optional<int> rot_bits, pos_bits, fragment_frames, format_version;
};

// Owns what PackInput points at.
struct PreparedPack {
  std::vector<MarkerSet> face;  // one per take with markers, on the take's BVH grid
  packer::PackInput input;
};

// The face markers of `take` (its Face markers only) sampled at every BVH frame: linear
// interpolation between the two nearest C3D frames, invalid where either is invalid or the BVH frame
// lies outside the C3D's span.
MarkerSet markers_on_motion_grid(const corpus::Take& take);

// `corpus` must outlive the result (sequences point at its motions).
Result<PreparedPack> prepare_pack(const corpus::Corpus& corpus, const QuantisationOverrides& overrides);

// Millimetres per unit of the manifest ("mm", "cm", "m"); 10 for anything unknown is never used:
// the manifest parser accepts only those three.
double millimetres_per_unit(std::string_view unit);

}  // namespace signcom::tool
