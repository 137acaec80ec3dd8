#pragma once
// VRM's humanoid and expression declarations (VRM 0.x extension `VRM`, VRM 1.0 `VRMC_vrm`) read
// from a parsed glTF model into Avatar::humanoid, Avatar::expressions and Avatar::format.

#include <vector>

#include <signcom/gltf/tiny_gltf.h>

#include "signcom/core/error.h"
#include "signcom/render/avatar.h"

namespace signcom::render::detail {

// `gltf_to_avatar` maps file node indices to avatar node indices. A file without either extension
// leaves `out` as it is. Errors: bad_value (a declaration of the wrong JSON type), out_of_bounds
// (a node, mesh or morph target that does not exist); the message names the bone or expression.
Result<void> read_vrm(const tinygltf::Model& model, const std::vector<int>& gltf_to_avatar, Avatar& out);

}  // namespace signcom::render::detail
