#pragma once
// Checked reading of glTF accessors (strided views, normalised integers, sparse substitution).

#include <cstdint>
#include <string>
#include <vector>

#include <signcom/gltf/tiny_gltf.h>

#include "signcom/core/error.h"

namespace signcom::render::detail {

// Number of components of a TINYGLTF_TYPE_* value (SCALAR 1 ... MAT4 16), 0 when unknown.
int type_components(int type);

// Reads accessor `index` as floats: count * components values. Integer components are converted
// with glTF's normalisation rule when the accessor is normalized, as plain values otherwise.
// `want_components` (if > 0) must equal the accessor's component count.
Result<std::vector<float>> read_floats(const tinygltf::Model& model, int index, int want_components,
                                       const std::string& what);

// Reads an integer accessor (UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT) as 32-bit values.
Result<std::vector<std::uint32_t>> read_uints(const tinygltf::Model& model, int index,
                                              int want_components, const std::string& what);

}  // namespace signcom::render::detail
