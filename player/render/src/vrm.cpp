#include "vrm.h"

#include <algorithm>
#include <array>
#include <string_view>
#include <utility>

#include "signcom/core/strfmt.h"

namespace signcom::render::detail {
namespace {

using tinygltf::Value;

bool valid_index(int i, std::size_t size) {
  return i >= 0 && static_cast<std::size_t>(i) < size;
}

// VRM 0.x preset names -> VRM 1.0 preset names (the 1.0 spec's migration table).
std::string preset_name_1_0(std::string_view preset0) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 17> kRename{{
      {"a", "aa"},
      {"i", "ih"},
      {"u", "ou"},
      {"e", "ee"},
      {"o", "oh"},
      {"blink", "blink"},
      {"blink_l", "blinkLeft"},
      {"blink_r", "blinkRight"},
      {"joy", "happy"},
      {"angry", "angry"},
      {"sorrow", "sad"},
      {"fun", "relaxed"},
      {"lookup", "lookUp"},
      {"lookdown", "lookDown"},
      {"lookleft", "lookLeft"},
      {"lookright", "lookRight"},
      {"neutral", "neutral"},
  }};
  for (const auto& [from, to] : kRename)
    if (from == preset0) return std::string(to);
  return {};
}

int int_field(const Value& v, const char* key) {
  return v.Has(key) && v.Get(key).IsNumber() ? v.Get(key).GetNumberAsInt() : kNone;
}

Result<void> check_bind(const Avatar& out, const ExpressionBind& b, const std::string& where) {
  if (!valid_index(b.mesh, out.meshes.size())) {
    return fail(ErrorCode::out_of_bounds, where, strfmt("mesh {} does not exist", b.mesh));
  }
  if (!valid_index(b.target, out.meshes[static_cast<std::size_t>(b.mesh)].target_count())) {
    return fail(ErrorCode::out_of_bounds, where,
                strfmt("morph target {} of mesh {} does not exist (it has {})", b.target, b.mesh,
                       out.meshes[static_cast<std::size_t>(b.mesh)].target_count()));
  }
  return {};
}

Result<void> add_bone(const std::vector<int>& gltf_to_avatar, std::string bone, int node,
                      const std::string& where, Avatar& out) {
  if (!valid_index(node, gltf_to_avatar.size())) {
    return fail(ErrorCode::out_of_bounds, where,
                strfmt("humanoid bone '{}' names node {}, which does not exist", bone, node));
  }
  out.humanoid.push_back({std::move(bone), gltf_to_avatar[static_cast<std::size_t>(node)]});
  return {};
}

Result<void> read_vrm0(const Value& vrm, const std::vector<int>& gltf_to_avatar, Avatar& out) {
  const std::string where = out.source + " VRM";
  if (!vrm.IsObject()) return fail(ErrorCode::bad_value, where, "the extension is not a JSON object");
  out.format = AvatarFormat::vrm0;
  if (vrm.Has("humanoid") && vrm.Get("humanoid").Has("humanBones")) {
    const Value& bones = vrm.Get("humanoid").Get("humanBones");
    if (!bones.IsArray()) return fail(ErrorCode::bad_value, where + " humanoid.humanBones", "not an array");
    for (std::size_t i = 0; i < bones.ArrayLen(); ++i) {
      const Value& b = bones.Get(static_cast<int>(i));
      if (!b.Has("bone") || !b.Get("bone").IsString()) {
        return fail(ErrorCode::bad_value, strfmt("{} humanoid.humanBones[{}]", where, i), "has no bone name");
      }
      auto r = add_bone(gltf_to_avatar, b.Get("bone").Get<std::string>(), int_field(b, "node"),
                        strfmt("{} humanoid.humanBones[{}]", where, i), out);
      if (!r) return r;
    }
  }
  if (vrm.Has("blendShapeMaster") && vrm.Get("blendShapeMaster").Has("blendShapeGroups")) {
    const Value& groups = vrm.Get("blendShapeMaster").Get("blendShapeGroups");
    if (!groups.IsArray()) return fail(ErrorCode::bad_value, where + " blendShapeGroups", "not an array");
    for (std::size_t g = 0; g < groups.ArrayLen(); ++g) {
      const Value& group = groups.Get(static_cast<int>(g));
      const std::string gw = strfmt("{} blendShapeGroups[{}]", where, g);
      Expression e;
      if (group.Has("presetName") && group.Get("presetName").IsString())
        e.name = preset_name_1_0(group.Get("presetName").Get<std::string>());
      if (e.name.empty() && group.Has("name") && group.Get("name").IsString())
        e.name = group.Get("name").Get<std::string>();
      if (e.name.empty()) continue;
      if (group.Has("binds") && group.Get("binds").IsArray()) {
        const Value& binds = group.Get("binds");
        for (std::size_t k = 0; k < binds.ArrayLen(); ++k) {
          const Value& b = binds.Get(static_cast<int>(k));
          ExpressionBind eb;
          eb.mesh = int_field(b, "mesh");
          eb.target = int_field(b, "index");
          // VRM 0.x weights are percentages.
          eb.weight = b.Has("weight") && b.Get("weight").IsNumber()
                          ? static_cast<float>(b.Get("weight").GetNumberAsDouble() / 100.0)
                          : 1.0f;
          if (auto r = check_bind(out, eb, strfmt("{} '{}' bind {}", gw, e.name, k)); !r) return r;
          e.binds.push_back(eb);
        }
      }
      out.expressions.push_back(std::move(e));
    }
  }
  return {};
}

Result<void> read_expressions1(const tinygltf::Model& model, const Value& group, const std::string& where,
                               Avatar& out) {
  if (!group.IsObject()) return fail(ErrorCode::bad_value, where, "not a JSON object");
  for (const std::string& name : group.Keys()) {
    const Value& ex = group.Get(name);
    Expression e;
    e.name = name;
    if (ex.Has("morphTargetBinds") && ex.Get("morphTargetBinds").IsArray()) {
      const Value& binds = ex.Get("morphTargetBinds");
      for (std::size_t k = 0; k < binds.ArrayLen(); ++k) {
        const Value& b = binds.Get(static_cast<int>(k));
        const std::string bw = strfmt("{} '{}' morphTargetBinds[{}]", where, name, k);
        const int node = int_field(b, "node");
        if (!valid_index(node, model.nodes.size())) {
          return fail(ErrorCode::out_of_bounds, bw, strfmt("node {} does not exist", node));
        }
        ExpressionBind eb;
        eb.mesh = model.nodes[static_cast<std::size_t>(node)].mesh;
        eb.target = int_field(b, "index");
        eb.weight = b.Has("weight") && b.Get("weight").IsNumber()
                        ? static_cast<float>(b.Get("weight").GetNumberAsDouble())
                        : 1.0f;
        if (auto r = check_bind(out, eb, bw); !r) return r;
        e.binds.push_back(eb);
      }
    }
    out.expressions.push_back(std::move(e));
  }
  return {};
}

Result<void> read_vrm1(const tinygltf::Model& model, const Value& vrm, const std::vector<int>& gltf_to_avatar,
                       Avatar& out) {
  const std::string where = out.source + " VRMC_vrm";
  if (!vrm.IsObject()) return fail(ErrorCode::bad_value, where, "the extension is not a JSON object");
  out.format = AvatarFormat::vrm1;
  if (vrm.Has("humanoid") && vrm.Get("humanoid").Has("humanBones")) {
    const Value& bones = vrm.Get("humanoid").Get("humanBones");
    if (!bones.IsObject()) return fail(ErrorCode::bad_value, where + " humanoid.humanBones", "not an object");
    for (const std::string& bone : bones.Keys()) {
      auto r = add_bone(gltf_to_avatar, bone, int_field(bones.Get(bone), "node"),
                        where + " humanoid.humanBones", out);
      if (!r) return r;
    }
  }
  if (vrm.Has("expressions")) {
    const Value& ex = vrm.Get("expressions");
    for (const char* kind : {"preset", "custom"}) {
      if (!ex.Has(kind)) continue;
      if (auto r = read_expressions1(model, ex.Get(kind), strfmt("{} expressions.{}", where, kind), out); !r)
        return r;
    }
  }
  return {};
}

}  // namespace

Result<void> read_vrm(const tinygltf::Model& model, const std::vector<int>& gltf_to_avatar, Avatar& out) {
  if (const auto it = model.extensions.find("VRMC_vrm"); it != model.extensions.end()) {
    return read_vrm1(model, it->second, gltf_to_avatar, out);
  }
  if (const auto it = model.extensions.find("VRM"); it != model.extensions.end()) {
    return read_vrm0(it->second, gltf_to_avatar, out);
  }
  return {};
}

}  // namespace signcom::render::detail
