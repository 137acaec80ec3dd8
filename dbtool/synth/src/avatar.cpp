// `synth avatar`: assembles the sample signer's parts into a skinned, morphing binary glTF 2.0
// (metres, Y up, facing +Z) with tinygltf (signcom::gltf: Debian's header under a private namespace).

#include "signcom/synth/avatar.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <signcom/gltf/tiny_gltf.h>

#include <glm/geometric.hpp>

#include "avatar_parts.h"
#include "signcom/synth/face_rig.h"
#include "signcom/synth/skeleton.h"

namespace signcom::synth {
namespace {

constexpr float kMetresPerCentimetre = 0.01f;

// sRGB 8-bit colour to glTF's linear baseColorFactor.
std::vector<double> linear_colour(int r, int g, int b) {
  auto lin = [](int c) { return std::pow(static_cast<double>(c) / 255.0, 2.2); };
  return {lin(r), lin(g), lin(b), 1.0};
}

struct MaterialSpec {
  const char* name;
  int r, g, b;
  double roughness;
};

constexpr MaterialSpec kMaterials[] = {
    {"skin", 238, 190, 160, 0.7}, {"shirt", 46, 72, 120, 0.9}, {"trousers", 50, 52, 60, 0.9},
    {"shoes", 40, 32, 28, 0.6},   {"hair", 90, 58, 38, 0.8},   {"sclera", 245, 245, 240, 0.3},
    {"iris", 92, 64, 40, 0.3},    {"pupil", 10, 10, 12, 0.2},  {"mouth", 120, 40, 45, 0.8},
};

// Appends typed arrays to the model's single buffer, one buffer view each (4-byte aligned).
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  int view(const void* data, std::size_t bytes, int target) {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4 != 0) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  int accessor(int view_index, int component, int type, std::size_t count, std::vector<double> min = {},
               std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view_index;
    a.componentType = component;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model_.accessors.push_back(std::move(a));
    return static_cast<int>(model_.accessors.size() - 1);
  }

  tinygltf::Accessor& at(int index) { return model_.accessors[static_cast<std::size_t>(index)]; }

 private:
  tinygltf::Model& model_;
};

void bounds(std::span<const glm::vec3> v, std::vector<double>& lo, std::vector<double>& hi) {
  glm::vec3 mn(0.0f), mx(0.0f);
  if (!v.empty()) mn = mx = v[0];
  for (const glm::vec3& p : v) {
    mn = glm::min(mn, p);
    mx = glm::max(mx, p);
  }
  lo = {mn.x, mn.y, mn.z};
  hi = {mx.x, mx.y, mx.z};
}

int vec3_accessor(BufferWriter& w, std::span<const glm::vec3> v, int target, bool with_bounds) {
  const int view = w.view(v.data(), v.size_bytes(), target);
  std::vector<double> lo, hi;
  if (with_bounds) bounds(v, lo, hi);
  return w.accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, v.size(), lo, hi);
}

// A morph-target delta accessor, sparse (only `rows`) or dense. The bounds cover every vertex.
int delta_accessor(BufferWriter& w, const std::vector<glm::vec3>& delta,
                   const std::vector<std::uint32_t>& rows, bool sparse, bool with_bounds) {
  if (!sparse) return vec3_accessor(w, delta, TINYGLTF_TARGET_ARRAY_BUFFER, with_bounds);
  std::vector<glm::vec3> values;
  values.reserve(rows.size());
  for (std::uint32_t r : rows) values.push_back(delta[r]);
  std::vector<double> lo, hi;
  if (with_bounds) {
    bounds(values, lo, hi);
    if (rows.size() < delta.size()) {  // the implicit zeros count too
      for (int c = 0; c < 3; ++c) {
        lo[static_cast<std::size_t>(c)] = std::min(lo[static_cast<std::size_t>(c)], 0.0);
        hi[static_cast<std::size_t>(c)] = std::max(hi[static_cast<std::size_t>(c)], 0.0);
      }
    }
  }
  const int index_view = w.view(rows.data(), rows.size() * sizeof(std::uint32_t), 0);
  const int value_view = w.view(values.data(), values.size() * sizeof(glm::vec3), 0);
  const int acc = w.accessor(-1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, delta.size(), lo, hi);
  tinygltf::Accessor& a = w.at(acc);
  a.sparse.isSparse = true;
  a.sparse.count = static_cast<int>(rows.size());
  a.sparse.indices.bufferView = index_view;
  a.sparse.indices.byteOffset = 0;
  a.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  a.sparse.values.bufferView = value_view;
  a.sparse.values.byteOffset = 0;
  return acc;
}

struct Counts {
  std::size_t primitives = 0, vertices = 0, triangles = 0;
};

// Writes one primitive's vertex data (converted to metres) and indices.
tinygltf::Primitive write_primitive(BufferWriter& w, const mesh::Primitive& prim,
                                    const std::map<std::string, int>& materials, Counts& counts) {
  std::vector<glm::vec3> metres(prim.positions.size());
  for (std::size_t i = 0; i < metres.size(); ++i) metres[i] = prim.positions[i] * kMetresPerCentimetre;
  tinygltf::Primitive out;
  out.mode = TINYGLTF_MODE_TRIANGLES;
  out.material = materials.at(prim.material);
  out.attributes["POSITION"] = vec3_accessor(w, metres, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  out.attributes["NORMAL"] = vec3_accessor(w, prim.normals, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  const int jv =
      w.view(prim.joints.data(), prim.joints.size() * sizeof(prim.joints[0]), TINYGLTF_TARGET_ARRAY_BUFFER);
  out.attributes["JOINTS_0"] =
      w.accessor(jv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, prim.joints.size());
  const int wv = w.view(prim.weights.data(), prim.weights.size() * sizeof(prim.weights[0]),
                        TINYGLTF_TARGET_ARRAY_BUFFER);
  out.attributes["WEIGHTS_0"] =
      w.accessor(wv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, prim.weights.size());
  const int iv = w.view(prim.indices.data(), prim.indices.size() * sizeof(std::uint32_t),
                        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  out.indices =
      w.accessor(iv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, prim.indices.size());
  counts.primitives += 1;
  counts.vertices += prim.positions.size();
  counts.triangles += prim.triangle_count();
  return out;
}

void add_targets(BufferWriter& w, const avatar::MorphPrimitive& m, bool sparse, tinygltf::Primitive& out) {
  const std::size_t n = m.prim.positions.size();
  for (std::size_t k = 0; k < m.target_positions.size(); ++k) {
    std::vector<glm::vec3> dp(n);
    for (std::size_t v = 0; v < n; ++v) dp[v] = m.target_positions[k][v] * kMetresPerCentimetre;
    const std::vector<glm::vec3>& dn = m.target_normals[k];
    std::vector<std::uint32_t> rows;
    for (std::size_t v = 0; v < n; ++v) {
      if (dp[v] != glm::vec3(0.0f) || glm::length(dn[v]) > 1e-5f)
        rows.push_back(static_cast<std::uint32_t>(v));
    }
    // A sparse accessor holds at least one entry: a blendshape that leaves this primitive alone
    // stores vertex 0's (zero) delta.
    if (rows.empty()) rows.push_back(0);
    std::map<std::string, int> target;
    target["POSITION"] = delta_accessor(w, dp, rows, sparse, true);
    target["NORMAL"] = delta_accessor(w, dn, rows, sparse, false);
    out.targets.push_back(std::move(target));
  }
}

tinygltf::Model build_model(const SynthAvatarOptions& options, SynthAvatarReport& report) {
  const Skeleton skeleton = make_signer_skeleton();
  const mesh::Bones bones = mesh::make_bones(skeleton);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "signcom-dbtool synth avatar";
  BufferWriter w(model);

  std::map<std::string, int> materials;
  for (const MaterialSpec& m : kMaterials) {
    tinygltf::Material mat;
    mat.name = m.name;
    mat.pbrMetallicRoughness.baseColorFactor = linear_colour(m.r, m.g, m.b);
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = m.roughness;
    materials[m.name] = static_cast<int>(model.materials.size());
    model.materials.push_back(std::move(mat));
  }

  // Joints: nodes 0 .. J-1 in skeleton order, translations in metres, bind pose = T-pose.
  const std::size_t joint_count = skeleton.joint_count();
  for (std::size_t i = 0; i < joint_count; ++i) {
    tinygltf::Node node;
    node.name = skeleton.names[i];
    const glm::vec3 t = skeleton.offsets[i] * kMetresPerCentimetre;
    node.translation = {t.x, t.y, t.z};
    model.nodes.push_back(std::move(node));
  }
  for (std::size_t i = 1; i < joint_count; ++i) {
    model.nodes[static_cast<std::size_t>(skeleton.parents[i])].children.push_back(static_cast<int>(i));
  }
  tinygltf::Skin skin;
  skin.name = "SignerSkin";
  skin.skeleton = 0;
  std::vector<float> ibm(16 * joint_count, 0.0f);
  for (std::size_t i = 0; i < joint_count; ++i) {
    float* m = &ibm[16 * i];
    m[0] = m[5] = m[10] = m[15] = 1.0f;
    const glm::vec3 p = bones.head[i] * kMetresPerCentimetre;
    m[12] = -p.x;
    m[13] = -p.y;
    m[14] = -p.z;
    skin.joints.push_back(static_cast<int>(i));
  }
  const int ibm_view = w.view(ibm.data(), ibm.size() * sizeof(float), 0);
  skin.inverseBindMatrices =
      w.accessor(ibm_view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, joint_count);
  model.skins.push_back(std::move(skin));

  tinygltf::Scene scene;
  scene.name = "Signer";
  scene.nodes.push_back(0);
  Counts counts;
  std::vector<avatar::MeshPart> parts;
  parts.push_back(avatar::build_body(skeleton, bones));
  parts.push_back(avatar::build_head(skeleton, bones));
  parts.push_back(avatar::build_eyes(skeleton, bones));
  parts.push_back(avatar::build_hair(skeleton, bones));
  for (const avatar::MeshPart& part : parts) {
    tinygltf::Mesh mesh;
    mesh.name = part.name;
    for (const mesh::Primitive& prim : part.primitives)
      mesh.primitives.push_back(write_primitive(w, prim, materials, counts));
    if (!part.morph_primitives.empty()) {
      for (const avatar::MorphPrimitive& m : part.morph_primitives) {
        tinygltf::Primitive prim = write_primitive(w, m.prim, materials, counts);
        add_targets(w, m, options.sparse_morph_targets, prim);
        mesh.primitives.push_back(std::move(prim));
      }
      tinygltf::Value::Array names;
      for (std::string_view n : arkit_blendshape_names()) names.emplace_back(std::string(n));
      tinygltf::Value::Object extras;
      extras["targetNames"] = tinygltf::Value(std::move(names));
      mesh.extras = tinygltf::Value(std::move(extras));
      mesh.weights.assign(arkit_blendshape_names().size(), 0.0);
      report.morph_targets = arkit_blendshape_names().size();
    }
    model.meshes.push_back(std::move(mesh));
    tinygltf::Node node;
    node.name = part.name;
    node.mesh = static_cast<int>(model.meshes.size() - 1);
    node.skin = 0;
    model.nodes.push_back(std::move(node));
    scene.nodes.push_back(static_cast<int>(model.nodes.size() - 1));
  }
  model.scenes.push_back(std::move(scene));
  model.defaultScene = 0;
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);

  report.joints = joint_count;
  report.meshes = model.meshes.size();
  report.primitives = counts.primitives;
  report.vertices = counts.vertices;
  report.triangles = counts.triangles;
  return model;
}

}  // namespace

Result<std::vector<std::uint8_t>> build_sample_avatar_glb(const SynthAvatarOptions& options,
                                                          SynthAvatarReport* report) {
  SynthAvatarReport local;
  tinygltf::Model model = build_model(options, local);
  std::ostringstream stream(std::ios::binary);
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, true)) {
    return fail(ErrorCode::io, "synth avatar", "tinygltf could not serialise the avatar model");
  }
  const std::string bytes = stream.str();
  local.file_bytes = bytes.size();
  if (report != nullptr) *report = local;
  return std::vector<std::uint8_t>(bytes.begin(), bytes.end());
}

Result<SynthAvatarReport> write_sample_avatar(const std::filesystem::path& out_glb,
                                              const SynthAvatarOptions& options) {
  const std::filesystem::path folder = out_glb.parent_path();
  std::error_code ec;
  if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
    return fail(ErrorCode::io, out_glb.string(), "the folder '" + folder.string() + "' does not exist");
  }
  SynthAvatarReport report;
  auto glb = build_sample_avatar_glb(options, &report);
  if (!glb) return std::unexpected(glb.error());
  std::ofstream out(out_glb, std::ios::binary | std::ios::trunc);
  if (!out) return fail(ErrorCode::io, out_glb.string(), "cannot open the file for writing");
  out.write(reinterpret_cast<const char*>(glb->data()), static_cast<std::streamsize>(glb->size()));
  out.close();
  if (!out)
    return fail(ErrorCode::io, out_glb.string(), "writing " + std::to_string(glb->size()) + " bytes failed");
  return report;
}

}  // namespace signcom::synth
