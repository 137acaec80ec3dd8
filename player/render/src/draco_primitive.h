#pragma once
// KHR_draco_mesh_compression: a primitive's attributes and indices decoded with Debian's libdraco
// (tinygltf is built without Draco support, so the extension object is decoded here).

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <signcom/gltf/tiny_gltf.h>

#include "signcom/core/error.h"

namespace signcom::render::detail {

struct DracoPrimitive {
  std::size_t points = 0;
  std::map<std::string, std::vector<float>> attributes;  // glTF name -> points * components values
  std::map<std::string, int> components;
  std::vector<std::uint32_t> indices;
};

// Decodes `extension` (the primitive's KHR_draco_mesh_compression object: bufferView and
// attributes {glTF name: Draco unique id}). ErrorCode::decode when Draco refuses the bytes,
// bad_value / out_of_bounds for a malformed extension object.
Result<DracoPrimitive> decode_draco_primitive(const tinygltf::Model& model, const tinygltf::Value& extension,
                                              const std::string& where);

}  // namespace signcom::render::detail

namespace signcom::render::detail {

// tinygltf 2.7 without Draco refuses a primitive whose `indices` accessor has no bufferView, which
// is how Draco-compressed files are written. When the glTF (JSON or GLB) uses
// KHR_draco_mesh_compression, returns a copy whose Draco primitives have no `indices` (the Draco
// data carries them); std::nullopt when nothing needs changing or the JSON does not parse (then
// tinygltf reports the problem itself).
std::optional<std::vector<std::uint8_t>> strip_draco_indices(std::span<const std::uint8_t> bytes);

}  // namespace signcom::render::detail
