#include "material_load.h"

#include <algorithm>
#include <cstring>
#include <optional>

#include "signcom/core/strfmt.h"

namespace signcom::render::detail {
namespace {

bool valid_index(int i, std::size_t size) {
  return i >= 0 && static_cast<std::size_t>(i) < size;
}

Result<ImageRgba8> to_rgba8(tinygltf::Image& src, const std::string& where) {
  const std::size_t px =
      static_cast<std::size_t>(std::max(src.width, 0)) * static_cast<std::size_t>(std::max(src.height, 0));
  const int comps = src.component;
  const int bytes = src.bits == 16 ? 2 : 1;
  if (px == 0 || comps < 1 || comps > 4 || src.image.size() < px * static_cast<std::size_t>(comps * bytes)) {
    return fail(
        ErrorCode::unsupported, where,
        strfmt("not decoded ({}x{}, {} components, {} bits): PNG, JPEG and WebP images inside the file "
               "are read",
               src.width, src.height, comps, src.bits));
  }
  ImageRgba8 dst;
  dst.width = src.width;
  dst.height = src.height;
  if (comps == 4 && bytes == 1) {
    dst.pixels = std::move(src.image);
    dst.pixels.resize(px * 4);
    return dst;
  }
  dst.pixels.resize(px * 4);
  const auto stride = static_cast<std::size_t>(comps * bytes);
  for (std::size_t p = 0; p < px; ++p) {
    std::uint8_t c[4] = {0, 0, 0, 255};
    for (int k = 0; k < comps; ++k)  // the high byte of each 16-bit little-endian component
      c[k] = src.image[p * stride + static_cast<std::size_t>(k * bytes + bytes - 1)];
    if (comps <= 2) {  // grey (+ alpha)
      c[3] = comps == 2 ? c[1] : 255;
      c[1] = c[2] = c[0];
    }
    std::memcpy(&dst.pixels[p * 4], c, 4);
  }
  return dst;
}

// A number array of length 2 from `v`.
std::optional<glm::vec2> vec2_of(const tinygltf::Value& v) {
  if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber()) return std::nullopt;
  return glm::vec2(static_cast<float>(v.Get(0).GetNumberAsDouble()),
                   static_cast<float>(v.Get(1).GetNumberAsDouble()));
}

// KHR_texture_transform of a base-colour texture reference, when it has one.
Result<void> read_texture_transform(const tinygltf::ExtensionMap& extensions, Material& dst,
                                    const std::string& where) {
  const auto it = extensions.find("KHR_texture_transform");
  if (it == extensions.end()) return {};
  const std::string w = where + " baseColorTexture KHR_texture_transform";
  const tinygltf::Value& t = it->second;
  if (!t.IsObject()) return fail(ErrorCode::bad_value, w, "the extension is not a JSON object");
  if (t.Has("offset")) {
    const auto v = vec2_of(t.Get("offset"));
    if (!v) return fail(ErrorCode::bad_value, w, "offset is not an array of 2 numbers");
    dst.base_uv_offset = *v;
  }
  if (t.Has("scale")) {
    const auto v = vec2_of(t.Get("scale"));
    if (!v) return fail(ErrorCode::bad_value, w, "scale is not an array of 2 numbers");
    dst.base_uv_scale = *v;
  }
  if (t.Has("rotation")) {
    if (!t.Get("rotation").IsNumber()) return fail(ErrorCode::bad_value, w, "rotation is not a number");
    dst.base_uv_rotation = static_cast<float>(t.Get("rotation").GetNumberAsDouble());
  }
  if (t.Has("texCoord")) {
    const tinygltf::Value& tc = t.Get("texCoord");
    if (!tc.IsInt()) return fail(ErrorCode::bad_value, w, "texCoord is not an integer");
    if (tc.GetNumberAsInt() != 0) {
      return fail(
          ErrorCode::unsupported, w,
          strfmt("texCoord {} overrides the texture's set (only TEXCOORD_0 is read)", tc.GetNumberAsInt()));
    }
  }
  return {};
}

Result<AlphaMode> alpha_mode(const std::string& mode, const std::string& where) {
  if (mode.empty() || mode == "OPAQUE") return AlphaMode::opaque;
  if (mode == "MASK") return AlphaMode::mask;
  if (mode == "BLEND") return AlphaMode::blend;
  return fail(ErrorCode::bad_value, where, strfmt("alphaMode '{}' (expected OPAQUE, MASK or BLEND)", mode));
}

// How materials use each image.
struct ImageUse {
  bool colour = false;
  bool normal = false;
};

Result<Material> load_material(const tinygltf::Model& model, const tinygltf::Material& src,
                               const std::string& where, std::vector<ImageUse>& uses) {
  Material dst;
  dst.name = src.name;
  const auto& pbr = src.pbrMetallicRoughness;
  if (pbr.baseColorFactor.size() == 4) {
    dst.base_color = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2],
                               pbr.baseColorFactor[3]);
  }
  dst.metallic = static_cast<float>(pbr.metallicFactor);
  dst.roughness = static_cast<float>(pbr.roughnessFactor);
  if (pbr.baseColorTexture.index >= 0) {
    auto image = texture_image(model, pbr.baseColorTexture.index, where + " baseColorTexture");
    if (!image) return std::unexpected(image.error());
    if (pbr.baseColorTexture.texCoord != 0) {
      return fail(ErrorCode::unsupported, where,
                  "baseColorTexture uses TEXCOORD_1 (only TEXCOORD_0 is read)");
    }
    if (auto r = read_texture_transform(pbr.baseColorTexture.extensions, dst, where); !r) {
      return std::unexpected(r.error());
    }
    dst.base_color_image = *image;
    uses[static_cast<std::size_t>(*image)].colour = true;
  }
  if (src.normalTexture.index >= 0) {
    auto image = texture_image(model, src.normalTexture.index, where + " normalTexture");
    if (!image) return std::unexpected(image.error());
    if (src.normalTexture.texCoord != 0) {
      return fail(ErrorCode::unsupported, where, "normalTexture uses TEXCOORD_1 (only TEXCOORD_0 is read)");
    }
    dst.normal_image = *image;
    dst.normal_scale = static_cast<float>(src.normalTexture.scale);
    uses[static_cast<std::size_t>(*image)].normal = true;
  }
  auto mode = alpha_mode(src.alphaMode, where);
  if (!mode) return std::unexpected(mode.error());
  dst.alpha_mode = *mode;
  dst.alpha_cutoff = static_cast<float>(src.alphaCutoff);
  dst.double_sided = src.doubleSided;
  return dst;
}

}  // namespace

Result<int> texture_image(const tinygltf::Model& model, int texture, const std::string& where) {
  if (!valid_index(texture, model.textures.size())) {
    return fail(ErrorCode::out_of_bounds, where, strfmt("texture {} does not exist", texture));
  }
  const tinygltf::Texture& t = model.textures[static_cast<std::size_t>(texture)];
  int image = t.source;
  if (const auto webp = t.extensions.find("EXT_texture_webp"); webp != t.extensions.end()) {
    if (!webp->second.IsObject() || !webp->second.Has("source") || !webp->second.Get("source").IsInt()) {
      return fail(ErrorCode::bad_value, where,
                  strfmt("texture {} EXT_texture_webp has no integer source", texture));
    }
    image = webp->second.Get("source").GetNumberAsInt();
  }
  if (!valid_index(image, model.images.size())) {
    return fail(ErrorCode::out_of_bounds, where,
                strfmt("texture {} shows image {}, which does not exist", texture, image));
  }
  return image;
}

Result<void> load_materials_and_images(tinygltf::Model& model, Avatar& out) {
  out.images.reserve(model.images.size());
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    auto image = to_rgba8(model.images[i], strfmt("{} image {} '{}'", out.source, i, model.images[i].name));
    if (!image) return std::unexpected(image.error());
    out.images.push_back(std::move(*image));
  }
  std::vector<ImageUse> uses(out.images.size());
  for (std::size_t m = 0; m < model.materials.size(); ++m) {
    const tinygltf::Material& src = model.materials[m];
    auto material = load_material(model, src, strfmt("{} material {} '{}'", out.source, m, src.name), uses);
    if (!material) return std::unexpected(material.error());
    out.materials.push_back(std::move(*material));
  }
  for (std::size_t i = 0; i < out.images.size(); ++i)
    out.images[i].srgb = !(uses[i].normal && !uses[i].colour);
  return {};
}

}  // namespace signcom::render::detail
