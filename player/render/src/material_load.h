#pragma once
// glTF images and materials -> Avatar::images and Avatar::materials: base colour (with
// KHR_texture_transform), normal map, alpha, and which images hold colour and which data.

#include <signcom/gltf/tiny_gltf.h>

#include <string>

#include "signcom/core/error.h"
#include "signcom/render/avatar.h"

namespace signcom::render::detail {

// The image texture `texture` shows: its EXT_texture_webp source when it has one, else its
// `source`. out_of_bounds when the texture or the image does not exist (`where` names the user).
Result<int> texture_image(const tinygltf::Model& model, int texture, const std::string& where);

// Takes the decoded images (moved out of `model` when already RGBA8; any other channel count, or
// 16 bits, is expanded to RGBA8) and reads the materials. Errors: unsupported (an
// image not decoded, a texture on a TEXCOORD other than 0), out_of_bounds (a texture or image index),
// bad_value (alphaMode, a malformed KHR_texture_transform). Images used only as normal maps get srgb = false.
Result<void> load_materials_and_images(tinygltf::Model& model, Avatar& out);

}  // namespace signcom::render::detail
