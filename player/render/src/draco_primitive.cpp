#include "draco_primitive.h"

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>
#include <nlohmann/json.hpp>

#include "glb_container.h"
#include "signcom/core/strfmt.h"

namespace signcom::render::detail {

Result<DracoPrimitive> decode_draco_primitive(const tinygltf::Model& model, const tinygltf::Value& extension,
                                              const std::string& where) {
  const std::string w = where + " KHR_draco_mesh_compression";
  if (!extension.IsObject() || !extension.Has("bufferView") || !extension.Get("bufferView").IsInt() ||
      !extension.Has("attributes") || !extension.Get("attributes").IsObject()) {
    return fail(ErrorCode::bad_value, w,
                "the extension needs an integer bufferView and an attributes object");
  }
  const int view = extension.Get("bufferView").GetNumberAsInt();
  if (view < 0 || static_cast<std::size_t>(view) >= model.bufferViews.size()) {
    return fail(ErrorCode::out_of_bounds, w, strfmt("bufferView {} does not exist", view));
  }
  const tinygltf::BufferView& bv = model.bufferViews[static_cast<std::size_t>(view)];
  if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= model.buffers.size()) {
    return fail(ErrorCode::out_of_bounds, w, strfmt("buffer {} does not exist", bv.buffer));
  }
  const std::vector<unsigned char>& data = model.buffers[static_cast<std::size_t>(bv.buffer)].data;
  if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset) {
    return fail(ErrorCode::out_of_bounds, w, strfmt("bufferView {} lies outside its buffer", view));
  }
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data.data() + bv.byteOffset), bv.byteLength);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok() || decoded.value() == nullptr) {
    return fail(ErrorCode::decode, w,
                strfmt("Draco refused the mesh: {}", decoded.status().error_msg_string()));
  }
  const draco::Mesh& mesh = *decoded.value();
  DracoPrimitive out;
  out.points = mesh.num_points();
  const tinygltf::Value& attrs = extension.Get("attributes");
  for (const std::string& name : attrs.Keys()) {
    const tinygltf::Value& id = attrs.Get(name);
    if (!id.IsInt()) return fail(ErrorCode::bad_value, w, strfmt("attribute {} has no integer id", name));
    const draco::PointAttribute* a =
        mesh.GetAttributeByUniqueId(static_cast<std::uint32_t>(id.GetNumberAsInt()));
    if (a == nullptr) {
      return fail(ErrorCode::decode, w,
                  strfmt("attribute {} (id {}) is not in the Draco mesh", name, id.GetNumberAsInt()));
    }
    const int comps = a->num_components();
    if (comps < 1 || comps > 4)
      return fail(ErrorCode::unsupported, w, strfmt("attribute {} has {} components", name, comps));
    std::vector<float>& values = out.attributes[name];
    values.resize(out.points * static_cast<std::size_t>(comps));
    for (std::size_t p = 0; p < out.points; ++p) {
      const draco::AttributeValueIndex v = a->mapped_index(draco::PointIndex(static_cast<std::uint32_t>(p)));
      if (!a->ConvertValue<float>(v, static_cast<std::int8_t>(comps),
                                  &values[p * static_cast<std::size_t>(comps)])) {
        return fail(ErrorCode::decode, w, strfmt("attribute {} value {} does not convert to float", name, p));
      }
    }
    out.components[name] = comps;
  }
  out.indices.reserve(static_cast<std::size_t>(mesh.num_faces()) * 3);
  for (std::uint32_t f = 0; f < mesh.num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh.face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) out.indices.push_back(face[k].value());
  }
  return out;
}

}  // namespace signcom::render::detail

namespace signcom::render::detail {
namespace {

// Removes `indices` from primitives with the Draco extension; false when there were none.
bool strip(nlohmann::json& doc) {
  bool changed = false;
  if (!doc.is_object() || !doc.contains("meshes") || !doc["meshes"].is_array()) return false;
  for (auto& mesh : doc["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (auto& prim : mesh["primitives"]) {
      if (prim.is_object() && prim.contains("extensions") && prim["extensions"].is_object() &&
          prim["extensions"].contains("KHR_draco_mesh_compression") && prim.contains("indices")) {
        prim.erase("indices");
        changed = true;
      }
    }
  }
  return changed;
}

}  // namespace

std::optional<std::vector<std::uint8_t>> strip_draco_indices(std::span<const std::uint8_t> bytes) {
  static constexpr std::string_view kExt = "KHR_draco_mesh_compression";
  const bool glb = is_glb(bytes);
  std::optional<GlbChunks> chunks;
  if (glb) {
    chunks = split_glb(bytes);
    if (!chunks) return std::nullopt;
  }
  const std::string_view json =
      glb ? chunks->json : std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (json.find(kExt) == std::string_view::npos) return std::nullopt;
  nlohmann::json doc = nlohmann::json::parse(json, nullptr, false);
  if (doc.is_discarded() || !strip(doc)) return std::nullopt;
  std::string text = doc.dump();
  if (!glb) return std::vector<std::uint8_t>(text.begin(), text.end());
  std::size_t bin_start = 0;
  return write_glb(std::move(text), chunks->bin, chunks->has_bin ? chunks->bin.size() : 0, bin_start);
}

}  // namespace signcom::render::detail
