#pragma once
// Checked reading of glTF accessors (strided views, normalised integers, sparse substitution).
// Every accessor is validated first (type, component type, count, stride, byte ranges of its
// view and of its sparse views); values are then converted in one typed loop per component type.

#include <signcom/gltf/tiny_gltf.h>

#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <span>
#include <string>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::render::detail {

// Number of components of a TINYGLTF_TYPE_* value (SCALAR 1 ... MAT4 16), 0 when unknown.
int type_components(int type);

// Reads accessor `index` as floats: count * components values. Integer components are converted
// with glTF's normalisation rule when the accessor is normalized (signed: max(v / max, -1),
// unsigned: v / max, as KHR_mesh_quantization uses them), as plain values otherwise.
// `want_components` (if > 0) must equal the accessor's component count.
Result<std::vector<float>> read_floats(const tinygltf::Model& model, int index, int want_components,
                                       const std::string& what);

// Reads an integer accessor (UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT) as 32-bit values.
Result<std::vector<std::uint32_t>> read_uints(const tinygltf::Model& model, int index, int want_components,
                                              const std::string& what);

// Reads a VEC2 / VEC3 / VEC4 accessor as read_floats does, straight into `out`, which must have
// one element per accessor element (ErrorCode::mismatch otherwise: "has N elements, POSITION has
// M", `out` being sized after the primitive's POSITION).
Result<void> read_vecs_into(const tinygltf::Model& model, int index, std::span<glm::vec2> out,
                            const std::string& what);
Result<void> read_vecs_into(const tinygltf::Model& model, int index, std::span<glm::vec3> out,
                            const std::string& what);
Result<void> read_vecs_into(const tinygltf::Model& model, int index, std::span<glm::vec4> out,
                            const std::string& what);

}  // namespace signcom::render::detail
