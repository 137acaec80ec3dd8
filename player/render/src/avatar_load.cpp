// glTF -> Avatar: one function per part of the file (nodes, meshes, skins, materials, images,
// animations), each checking every index it follows.

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include "signcom/core/strfmt.h"

#include <signcom/gltf/tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "accessor.h"
#include "draco_primitive.h"
#include "image_decode.h"
#include "material_load.h"
#include "meshopt_views.h"
#include "signcom/render/avatar.h"
#include "vrm.h"

namespace signcom::render {
namespace {

using detail::load_materials_and_images;
using detail::read_floats;
using detail::read_uints;

bool valid_index(int i, std::size_t size) {
  return i >= 0 && static_cast<std::size_t>(i) < size;
}

std::string node_where(const std::string& src, const tinygltf::Node& n, std::size_t i) {
  return strfmt("{} node {} '{}'", src, i, n.name);
}

Transform decompose(const std::vector<double>& m16) {
  glm::mat4 m(1.0f);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = static_cast<float>(m16[static_cast<std::size_t>(c * 4 + r)]);
  Transform t;
  t.translation = glm::vec3(m[3]);
  glm::vec3 cols[3] = {glm::vec3(m[0]), glm::vec3(m[1]), glm::vec3(m[2])};
  for (int i = 0; i < 3; ++i) t.scale[i] = glm::length(cols[i]);
  if (glm::dot(glm::cross(cols[0], cols[1]), cols[2]) < 0.0f) t.scale.x = -t.scale.x;
  glm::mat3 r;
  for (int i = 0; i < 3; ++i) r[i] = t.scale[i] != 0.0f ? cols[i] / t.scale[i] : glm::vec3(0.0f);
  t.rotation = glm::normalize(glm::quat_cast(r));
  return t;
}

// Nodes in parents-first order; fills `gltf_to_avatar`.
Result<void> load_nodes(const tinygltf::Model& model, Avatar& out, std::vector<int>& gltf_to_avatar) {
  const std::size_t n = model.nodes.size();
  std::vector<int> parent(n, kNone);
  for (std::size_t i = 0; i < n; ++i) {
    for (int c : model.nodes[i].children) {
      if (!valid_index(c, n) || static_cast<std::size_t>(c) == i) {
        return fail(ErrorCode::out_of_bounds, node_where(out.source, model.nodes[i], i),
                    strfmt("child {} is not a node of the file's {}", c, n));
      }
      if (parent[static_cast<std::size_t>(c)] != kNone) {
        return fail(ErrorCode::bad_value, node_where(out.source, model.nodes[i], i),
                    strfmt("child {} already has parent {}: glTF nodes form a forest", c,
                           parent[static_cast<std::size_t>(c)]));
      }
      parent[static_cast<std::size_t>(c)] = static_cast<int>(i);
    }
  }
  gltf_to_avatar.assign(n, kNone);
  std::vector<std::size_t> order;
  order.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (parent[i] == kNone) order.push_back(i);
  for (std::size_t k = 0; k < order.size(); ++k) {
    for (int c : model.nodes[order[k]].children) order.push_back(static_cast<std::size_t>(c));
  }
  if (order.size() != n) {
    return fail(ErrorCode::bad_value, out.source, "the node hierarchy has a cycle");
  }
  out.nodes.resize(n);
  for (std::size_t k = 0; k < n; ++k) gltf_to_avatar[order[k]] = static_cast<int>(k);
  for (std::size_t k = 0; k < n; ++k) {
    const tinygltf::Node& src = model.nodes[order[k]];
    AvatarNode& dst = out.nodes[k];
    dst.name = src.name;
    dst.gltf_index = static_cast<int>(order[k]);
    dst.parent =
        parent[order[k]] == kNone ? kNone : gltf_to_avatar[static_cast<std::size_t>(parent[order[k]])];
    if (src.mesh != -1 && !valid_index(src.mesh, model.meshes.size())) {
      return fail(ErrorCode::out_of_bounds, node_where(out.source, src, order[k]),
                  strfmt("mesh {} does not exist", src.mesh));
    }
    if (src.skin != -1 && !valid_index(src.skin, model.skins.size())) {
      return fail(ErrorCode::out_of_bounds, node_where(out.source, src, order[k]),
                  strfmt("skin {} does not exist", src.skin));
    }
    dst.mesh = src.mesh;
    dst.skin = src.skin;
    if (src.matrix.size() == 16) {
      dst.rest = decompose(src.matrix);
    } else {
      if (src.translation.size() == 3)
        dst.rest.translation = glm::vec3(src.translation[0], src.translation[1], src.translation[2]);
      if (src.rotation.size() == 4)
        dst.rest.rotation = glm::normalize(
            glm::quat(static_cast<float>(src.rotation[3]), static_cast<float>(src.rotation[0]),
                      static_cast<float>(src.rotation[1]), static_cast<float>(src.rotation[2])));
      if (src.scale.size() == 3) dst.rest.scale = glm::vec3(src.scale[0], src.scale[1], src.scale[2]);
    }
  }
  return {};
}

std::vector<std::string> target_names(const tinygltf::Mesh& mesh, std::size_t count) {
  std::vector<std::string> names(count);
  for (std::size_t k = 0; k < count; ++k) names[k] = strfmt("target{}", k);
  // mesh.extras.targetNames (three.js, Blender), else the first primitive's (VRM exporters).
  const tinygltf::Value* holder = mesh.extras.Has("targetNames") ? &mesh.extras
                                  : !mesh.primitives.empty() && mesh.primitives[0].extras.Has("targetNames")
                                      ? &mesh.primitives[0].extras
                                      : nullptr;
  if (holder != nullptr) {
    const tinygltf::Value& v = holder->Get("targetNames");
    if (v.IsArray()) {
      for (std::size_t k = 0; k < std::min(count, v.ArrayLen()); ++k) {
        if (v.Get(static_cast<int>(k)).IsString()) names[k] = v.Get(static_cast<int>(k)).Get<std::string>();
      }
    }
  }
  return names;
}

template <class V>
Result<std::vector<V>> to_vecs(const std::vector<float>& f, const std::string& what,
                               std::size_t expect_count) {
  constexpr int kComps = V::length();
  const std::size_t count = f.size() / kComps;
  if (expect_count != 0 && count != expect_count) {
    return fail(ErrorCode::mismatch, what, strfmt("has {} elements, POSITION has {}", count, expect_count));
  }
  std::vector<V> out(count);
  for (std::size_t i = 0; i < count; ++i)
    for (int c = 0; c < kComps; ++c) out[i][c] = f[i * kComps + static_cast<std::size_t>(c)];
  return out;
}

int attribute(const tinygltf::Primitive& p, const char* name) {
  const auto it = p.attributes.find(name);
  return it == p.attributes.end() ? -1 : it->second;
}

// Floats of attribute `name` (components `comps`): from the Draco data when it holds the attribute,
// else from the accessor; empty when the primitive has no such attribute.
Result<std::vector<float>> attribute_floats(const tinygltf::Model& model, const tinygltf::Primitive& src,
                                            const detail::DracoPrimitive* draco, const char* name, int comps,
                                            const std::string& what) {
  if (draco != nullptr) {
    const auto it = draco->attributes.find(name);
    if (it != draco->attributes.end()) {
      if (draco->components.at(name) != comps) {
        return fail(
            ErrorCode::bad_value, what,
            strfmt("Draco attribute has {} components, expected {}", draco->components.at(name), comps));
      }
      return it->second;
    }
  }
  const int a = attribute(src, name);
  if (a < 0) return std::vector<float>{};
  return read_floats(model, a, comps, what);
}

Result<Primitive> load_primitive(const tinygltf::Model& model, const tinygltf::Primitive& src,
                                 const std::string& where, std::size_t target_count,
                                 const AvatarLimits& limits) {
  if (src.mode != -1 && src.mode != TINYGLTF_MODE_TRIANGLES) {
    return fail(ErrorCode::unsupported, where,
                strfmt("primitive mode {} (only TRIANGLES, mode 4, is supported)", src.mode));
  }
  std::optional<detail::DracoPrimitive> draco;
  if (const auto ext = src.extensions.find("KHR_draco_mesh_compression"); ext != src.extensions.end()) {
    auto d = detail::decode_draco_primitive(model, ext->second, where);
    if (!d) return std::unexpected(d.error());
    draco = std::move(*d);
  }
  const detail::DracoPrimitive* dp = draco ? &*draco : nullptr;
  Primitive p;
  auto pos = attribute_floats(model, src, dp, "POSITION", 3, where + " POSITION");
  if (!pos) return std::unexpected(pos.error());
  if (pos->empty()) return fail(ErrorCode::unsupported, where, "primitive without POSITION");
  auto positions = to_vecs<glm::vec3>(*pos, where + " POSITION", 0);
  if (!positions) return std::unexpected(positions.error());
  p.positions = std::move(*positions);
  const std::size_t nv = p.positions.size();
  if (nv > limits.max_vertices_per_primitive) {
    return fail(ErrorCode::bad_value, where,
                strfmt("{} vertices exceed the limit {}", nv, limits.max_vertices_per_primitive));
  }
  auto normals = attribute_floats(model, src, dp, "NORMAL", 3, where + " NORMAL");
  if (!normals) return std::unexpected(normals.error());
  if (!normals->empty()) {
    auto v = to_vecs<glm::vec3>(*normals, where + " NORMAL", nv);
    if (!v) return std::unexpected(v.error());
    p.normals = std::move(*v);
  } else {
    p.normals.assign(nv, glm::vec3(0.0f, 0.0f, 1.0f));
  }
  auto uvs = attribute_floats(model, src, dp, "TEXCOORD_0", 2, where + " TEXCOORD_0");
  if (!uvs) return std::unexpected(uvs.error());
  if (!uvs->empty()) {
    auto v = to_vecs<glm::vec2>(*uvs, where + " TEXCOORD_0", nv);
    if (!v) return std::unexpected(v.error());
    p.uvs = std::move(*v);
  } else {
    p.uvs.assign(nv, glm::vec2(0.0f));
  }
  std::vector<std::uint32_t> joints;
  if (dp != nullptr && dp->attributes.count("JOINTS_0") != 0) {
    auto j = attribute_floats(model, src, dp, "JOINTS_0", 4, where + " JOINTS_0");
    if (!j) return std::unexpected(j.error());
    for (float v : *j)
      joints.push_back(v >= 0.0f && v <= 65535.0f ? static_cast<std::uint32_t>(v) : 0x10000u);
  } else if (const int ja = attribute(src, "JOINTS_0"); ja >= 0) {
    auto j = read_uints(model, ja, 4, where + " JOINTS_0");
    if (!j) return std::unexpected(j.error());
    joints = std::move(*j);
  }
  auto weights = attribute_floats(model, src, dp, "WEIGHTS_0", 4, where + " WEIGHTS_0");
  if (!weights) return std::unexpected(weights.error());
  p.skinned = !joints.empty() && !weights->empty();
  p.joints.assign(nv, glm::u16vec4(0));
  p.weights.assign(nv, glm::vec4(1.0f, 0.0f, 0.0f, 0.0f));
  if (p.skinned) {
    auto w = to_vecs<glm::vec4>(*weights, where + " WEIGHTS_0", nv);
    if (!w) return std::unexpected(w.error());
    if (joints.size() != nv * 4) {
      return fail(ErrorCode::mismatch, where + " JOINTS_0",
                  strfmt("has {} elements, POSITION has {}", joints.size() / 4, nv));
    }
    for (std::size_t v = 0; v < nv; ++v) {
      for (int c = 0; c < 4; ++c) {
        const std::uint32_t idx = joints[v * 4 + static_cast<std::size_t>(c)];
        if (idx > 0xffffu) {
          return fail(ErrorCode::bad_value, where + " JOINTS_0", strfmt("joint index {} > 65535", idx));
        }
        p.joints[v][c] = static_cast<std::uint16_t>(idx);
      }
      glm::vec4 wv = (*w)[v];
      const float sum = wv.x + wv.y + wv.z + wv.w;
      p.weights[v] = sum > 1e-6f ? wv / sum : glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
    }
  }
  if (dp != nullptr) {
    p.indices = dp->indices;
  } else if (src.indices >= 0) {
    auto idx = read_uints(model, src.indices, 1, where + " indices");
    if (!idx) return std::unexpected(idx.error());
    p.indices = std::move(*idx);
  } else {
    p.indices.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) p.indices[i] = static_cast<std::uint32_t>(i);
  }
  if (p.indices.size() % 3 != 0) {
    return fail(ErrorCode::bad_value, where + " indices",
                strfmt("{} indices is not a multiple of 3", p.indices.size()));
  }
  for (std::uint32_t i : p.indices) {
    if (i >= nv) {
      return fail(ErrorCode::out_of_bounds, where + " indices",
                  strfmt("index {} refers past the primitive's {} vertices", i, nv));
    }
  }
  if (src.targets.size() != target_count) {
    return fail(
        ErrorCode::mismatch, where,
        strfmt("has {} morph targets, the mesh's first primitive has {}", src.targets.size(), target_count));
  }
  p.morph_positions.assign(target_count * nv, glm::vec3(0.0f));
  p.morph_normals.assign(target_count * nv, glm::vec3(0.0f));
  for (std::size_t t = 0; t < target_count; ++t) {
    for (const auto& [attr, acc] : src.targets[t]) {
      std::vector<glm::vec3>* dst = attr == "POSITION" ? &p.morph_positions
                                    : attr == "NORMAL" ? &p.morph_normals
                                                       : nullptr;
      if (dst == nullptr) continue;  // TANGENT deltas are not used by this renderer.
      const std::span<glm::vec3> deltas(dst->data() + t * nv, nv);
      if (auto r = detail::read_vecs_into(model, acc, deltas, strfmt("{} target {} {}", where, t, attr));
          !r) {
        return std::unexpected(r.error());
      }
    }
  }
  if (src.material != -1 && !valid_index(src.material, model.materials.size())) {
    return fail(ErrorCode::out_of_bounds, where, strfmt("material {} does not exist", src.material));
  }
  p.material = src.material;
  return p;
}

Result<void> load_meshes(const tinygltf::Model& model, Avatar& out, const AvatarLimits& limits) {
  out.meshes.resize(model.meshes.size());
  for (std::size_t m = 0; m < model.meshes.size(); ++m) {
    const tinygltf::Mesh& src = model.meshes[m];
    Mesh& dst = out.meshes[m];
    dst.name = src.name;
    const std::size_t targets = src.primitives.empty() ? 0 : src.primitives[0].targets.size();
    const std::string where = strfmt("{} mesh {} '{}'", out.source, m, src.name);
    if (targets > limits.max_targets_per_mesh) {
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} morph targets exceed the limit {}", targets, limits.max_targets_per_mesh));
    }
    dst.target_names = target_names(src, targets);
    dst.default_weights.assign(targets, 0.0f);
    for (std::size_t k = 0; k < std::min(targets, src.weights.size()); ++k)
      dst.default_weights[k] = static_cast<float>(src.weights[k]);
    for (std::size_t p = 0; p < src.primitives.size(); ++p) {
      auto prim =
          load_primitive(model, src.primitives[p], strfmt("{} primitive {}", where, p), targets, limits);
      if (!prim) return std::unexpected(prim.error());
      dst.primitives.push_back(std::move(*prim));
    }
  }
  return {};
}

Result<void> load_skins(const tinygltf::Model& model, Avatar& out, const std::vector<int>& gltf_to_avatar,
                        const AvatarLimits& limits) {
  for (std::size_t s = 0; s < model.skins.size(); ++s) {
    const tinygltf::Skin& src = model.skins[s];
    const std::string where = strfmt("{} skin {} '{}'", out.source, s, src.name);
    if (src.joints.size() > limits.max_joints_per_skin) {
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} joints exceed the limit {}", src.joints.size(), limits.max_joints_per_skin));
    }
    Skin dst;
    dst.name = src.name;
    for (int j : src.joints) {
      if (!valid_index(j, model.nodes.size())) {
        return fail(ErrorCode::out_of_bounds, where, strfmt("joint {} is not a node", j));
      }
      dst.joints.push_back(gltf_to_avatar[static_cast<std::size_t>(j)]);
    }
    dst.inverse_bind.assign(dst.joints.size(), glm::mat4(1.0f));
    if (src.inverseBindMatrices >= 0) {
      auto m = read_floats(model, src.inverseBindMatrices, 16, where + " inverseBindMatrices");
      if (!m) return std::unexpected(m.error());
      if (m->size() != 16 * dst.joints.size()) {
        return fail(ErrorCode::mismatch, where,
                    strfmt("{} inverse bind matrices for {} joints", m->size() / 16, dst.joints.size()));
      }
      for (std::size_t j = 0; j < dst.joints.size(); ++j)
        dst.inverse_bind[j] = glm::make_mat4(m->data() + j * 16);
    }
    out.skins.push_back(std::move(dst));
  }
  // Every skinned primitive's joint indices must name a joint of the node's skin.
  for (const AvatarNode& node : out.nodes) {
    if (node.mesh == kNone) continue;
    const Mesh& mesh = out.meshes[static_cast<std::size_t>(node.mesh)];
    const std::size_t joints =
        node.skin == kNone ? 0 : out.skins[static_cast<std::size_t>(node.skin)].joints.size();
    for (const Primitive& p : mesh.primitives) {
      if (!p.skinned || node.skin == kNone) continue;
      for (const auto& j : p.joints) {
        if (j.x >= joints || j.y >= joints || j.z >= joints || j.w >= joints) {
          return fail(ErrorCode::out_of_bounds, strfmt("{} mesh '{}'", out.source, mesh.name),
                      strfmt("JOINTS_0 refers past the skin's {} joints", joints));
        }
      }
    }
  }
  return {};
}

Result<void> load_animations(const tinygltf::Model& model, Avatar& out,
                             const std::vector<int>& gltf_to_avatar) {
  for (std::size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& src = model.animations[a];
    const std::string where = strfmt("{} animation {} '{}'", out.source, a, src.name);
    Animation dst;
    dst.name = src.name;
    for (std::size_t c = 0; c < src.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = src.channels[c];
      const std::string cw = strfmt("{} channel {}", where, c);
      if (!valid_index(ch.target_node, model.nodes.size())) continue;  // glTF allows channels without a node
      if (!valid_index(ch.sampler, src.samplers.size())) {
        return fail(ErrorCode::out_of_bounds, cw, strfmt("sampler {} does not exist", ch.sampler));
      }
      const tinygltf::AnimationSampler& s = src.samplers[static_cast<std::size_t>(ch.sampler)];
      AnimationChannel out_ch;
      out_ch.node = gltf_to_avatar[static_cast<std::size_t>(ch.target_node)];
      std::size_t comps = 0;
      if (ch.target_path == "translation") {
        out_ch.path = AnimationChannel::Path::translation;
        comps = 3;
      } else if (ch.target_path == "rotation") {
        out_ch.path = AnimationChannel::Path::rotation;
        comps = 4;
      } else if (ch.target_path == "scale") {
        out_ch.path = AnimationChannel::Path::scale;
        comps = 3;
      } else if (ch.target_path == "weights") {
        out_ch.path = AnimationChannel::Path::weights;
        const int mesh = model.nodes[static_cast<std::size_t>(ch.target_node)].mesh;
        comps = mesh >= 0 ? out.meshes[static_cast<std::size_t>(mesh)].target_count() : 0;
        if (comps == 0)
          return fail(ErrorCode::bad_value, cw, "animates weights of a node without morph targets");
      } else {
        return fail(ErrorCode::unsupported, cw, strfmt("target path '{}'", ch.target_path));
      }
      if (s.interpolation == "STEP") {
        out_ch.interpolation = AnimationChannel::Interpolation::step;
      } else if (s.interpolation == "CUBICSPLINE") {
        out_ch.interpolation = AnimationChannel::Interpolation::cubic_spline;
      } else if (!s.interpolation.empty() && s.interpolation != "LINEAR") {
        return fail(ErrorCode::bad_value, cw, strfmt("interpolation '{}'", s.interpolation));
      }
      auto times = read_floats(model, s.input, 1, cw + " input");
      if (!times) return std::unexpected(times.error());
      auto values = read_floats(model, s.output, 0, cw + " output");
      if (!values) return std::unexpected(values.error());
      const std::size_t per_key =
          comps * (out_ch.interpolation == AnimationChannel::Interpolation::cubic_spline ? 3 : 1);
      if (times->empty() || values->size() != times->size() * per_key) {
        return fail(ErrorCode::mismatch, cw,
                    strfmt("{} keys but {} output values (expected {} per key)", times->size(),
                           values->size(), per_key));
      }
      for (std::size_t k = 1; k < times->size(); ++k) {
        if (!((*times)[k] >= (*times)[k - 1])) {
          return fail(ErrorCode::bad_value, cw + " input", strfmt("key times decrease at key {}", k));
        }
      }
      dst.duration = std::max(dst.duration, times->back());
      out_ch.times = std::move(*times);
      out_ch.values = std::move(*values);
      out_ch.components = comps;
      dst.channels.push_back(std::move(out_ch));
    }
    out.animations.push_back(std::move(dst));
  }
  return {};
}

// `model` is consumed: its decoded image pixels are moved into the avatar.
Result<Avatar> convert(tinygltf::Model& model, std::string source, const AvatarLimits& limits) {
  Avatar out;
  out.source = std::move(source);
  for (const std::string& ext : model.extensionsRequired) {
    if (ext == "KHR_draco_mesh_compression") continue;  // decoded with libdraco (draco_primitive.cpp)
    if (ext == "KHR_mesh_quantization") continue;       // integer attributes: accessor.cpp dequantises
    if (ext == "EXT_texture_webp") continue;            // decoded with libwebp (image_decode.cpp)
    if (ext == "KHR_texture_transform") continue;       // Material::base_uv_* (material_load.cpp)
    // EXT_meshopt_compression never gets here: meshopt_views.cpp decodes it and drops the name.
    return fail(ErrorCode::unsupported, out.source,
                strfmt("requires extension '{}', which is not supported", ext));
  }
  std::vector<int> gltf_to_avatar;
  if (auto r = load_nodes(model, out, gltf_to_avatar); !r) return std::unexpected(r.error());
  if (auto r = load_meshes(model, out, limits); !r) return std::unexpected(r.error());
  if (auto r = load_skins(model, out, gltf_to_avatar, limits); !r) return std::unexpected(r.error());
  if (auto r = load_materials_and_images(model, out); !r) return std::unexpected(r.error());
  if (auto r = load_animations(model, out, gltf_to_avatar); !r) return std::unexpected(r.error());
  if (auto r = detail::read_vrm(model, gltf_to_avatar, out); !r) return std::unexpected(r.error());
  return out;
}

}  // namespace

int Avatar::find_node(std::string_view name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return kNone;
}

int Avatar::find_animation(std::string_view name) const {
  for (std::size_t i = 0; i < animations.size(); ++i)
    if (animations[i].name == name) return static_cast<int>(i);
  return kNone;
}

namespace {

Result<Avatar> load_bytes(std::span<const std::uint8_t> bytes, std::string_view name,
                          const std::string& base_dir, const AvatarLimits& limits) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err;
  std::string warn;
  const std::string source(name);
  if (bytes.size() > 0xffffffffu) return fail(ErrorCode::bad_value, source, "file larger than 4 GiB");
  // Pre-passes over the file's JSON for what tinygltf 2.7 cannot read itself.
  auto meshopt = detail::plan_meshopt_views(bytes, source);
  if (!meshopt) return std::unexpected(meshopt.error());
  if (*meshopt) bytes = (*meshopt)->file;
  const std::optional<std::vector<std::uint8_t>> stripped = detail::strip_draco_indices(bytes);
  if (stripped) bytes = *stripped;
  detail::ImageDecoding images{source, std::nullopt};
  loader.SetImageLoader(&detail::decode_image, &images);
  bool ok = false;
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                     static_cast<unsigned int>(bytes.size()), base_dir);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                    static_cast<unsigned int>(bytes.size()), base_dir);
  }
  if (!ok && images.failure) return std::unexpected(*images.failure);
  if (!ok) {
    return fail(ErrorCode::syntax, source,
                strfmt("not a readable glTF 2.0 file: {}", err.empty() ? warn : err));
  }
  if (*meshopt) {
    if (auto r = detail::decode_meshopt_views(**meshopt, model, source); !r)
      return std::unexpected(r.error());
  }
  return convert(model, source, limits);
}

}  // namespace

Result<Avatar> load_avatar_from_memory(std::span<const std::uint8_t> bytes, std::string_view name,
                                       const AvatarLimits& limits) {
  return load_bytes(bytes, name, "", limits);
}

Result<Avatar> load_avatar(const std::filesystem::path& file, const AvatarLimits& limits) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return fail(ErrorCode::io, file.string(), "cannot open the file for reading");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return fail(ErrorCode::io, file.string(), "read failed");
  return load_bytes(bytes, file.string(), file.parent_path().string(), limits);
}

}  // namespace signcom::render
