#pragma once
// A glTF 2.0 avatar loaded into CPU memory, ready to upload: node hierarchy with rest transforms,
// skins, meshes with dense morph deltas, materials, decoded base-colour images and the file's own
// animations. Loading never throws and never crashes on a malformed file: every index, count and
// byte range is checked and a bad one is a Result error naming the accessor, node or feature.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_precision.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "signcom/core/error.h"

namespace signcom::render {

inline constexpr int kNone = -1;

// A node's local transform (glTF TRS; a node given as a matrix is decomposed at load).
struct Transform {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 scale{1.0f};
};

// Nodes are stored parents first (parent < index) whatever the file's order; `gltf_index` is the
// node's index in the file.
struct AvatarNode {
  std::string name;
  int parent = kNone;
  int gltf_index = kNone;
  int mesh = kNone;
  int skin = kNone;
  Transform rest;
};

struct Skin {
  std::string name;
  std::vector<int> joints;  // avatar node indices (not glTF indices)
  std::vector<glm::mat4> inverse_bind;
};

enum class AlphaMode : std::uint8_t { opaque, mask, blend };

struct Material {
  std::string name;
  glm::vec4 base_color{1.0f};    // linear RGBA
  int base_color_image = kNone;  // index into Avatar::images
  // KHR_texture_transform of the base-colour texture, to apply to TEXCOORD_0 as the extension
  // defines: uv' = T(offset) * R(rotation) * S(scale) * uv, the rotation in radians turning the
  // UVs counter-clockwise around the origin. Identity when the file has none.
  glm::vec2 base_uv_offset{0.0f};
  glm::vec2 base_uv_scale{1.0f};
  float base_uv_rotation = 0.0f;
  // Tangent-space normal map (material.normalTexture, TEXCOORD_0): index into Avatar::images and
  // the file's scale of its X and Y; kNone when there is none.
  int normal_image = kNone;
  float normal_scale = 1.0f;
  float metallic = 0.0f;
  float roughness = 1.0f;
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
};

// 8-bit RGBA pixels, rows top first.
struct ImageRgba8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
  // True for colour (sRGB-encoded) images; false for data images, those that materials use only
  // as normal maps (to be sampled without sRGB decoding).
  bool srgb = true;
};

// One triangle list. Attributes are expanded to one entry per vertex (defaults where the file has
// none: normal +Z, uv 0, joints 0 and weights {1,0,0,0}). Morph deltas are dense, target-major:
// morph_positions[t * vertex_count + v].
struct Primitive {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<std::uint32_t> indices;
  std::vector<glm::vec3> morph_positions;
  std::vector<glm::vec3> morph_normals;
  int material = kNone;  // kNone: the default material (white, opaque)
  bool skinned = false;  // the file has JOINTS_0 and WEIGHTS_0
  std::size_t vertex_count() const { return positions.size(); }
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
  std::vector<std::string> target_names;  // mesh.extras.targetNames, or "target<k>"
  std::vector<float> default_weights;     // mesh.weights, one per target (zeros by default)
  std::size_t target_count() const { return target_names.size(); }
};

// glTF animation channel: one node, one path, keyframes (times in seconds).
struct AnimationChannel {
  enum class Path : std::uint8_t { translation, rotation, scale, weights };
  enum class Interpolation : std::uint8_t { linear, step, cubic_spline };
  int node = kNone;  // avatar node index
  Path path = Path::rotation;
  Interpolation interpolation = Interpolation::linear;
  std::vector<float> times;
  // Output values flattened: 3 floats per key for T/S, 4 (x, y, z, w) for R, target_count for
  // weights; cubic splines store in-tangent, value, out-tangent per key.
  std::vector<float> values;
  std::size_t components = 0;  // floats per value element
};

struct Animation {
  std::string name;
  float duration = 0.0f;  // last key time of all channels
  std::vector<AnimationChannel> channels;
};

struct AvatarLimits {
  std::size_t max_joints_per_skin = 1024;
  std::size_t max_targets_per_mesh = 256;
  std::size_t max_vertices_per_primitive = 1u << 22;
};

// A bone of the file's own humanoid declaration (VRM 0.x `VRM.humanoid.humanBones`, VRM 1.0
// `VRMC_vrm.humanoid.humanBones`): the VRM bone name ("hips", "leftUpperArm", ...) and its node.
struct HumanoidBone {
  std::string bone;
  int node = kNone;  // avatar node index
};

// One morph target an expression drives, with its weight in [0, 1].
struct ExpressionBind {
  int mesh = kNone;
  int target = kNone;
  float weight = 1.0f;
};

// A named facial expression of the file (VRM 0.x blend-shape groups, VRM 1.0 expressions): `name`
// is the preset in VRM 1.0 spelling ("aa", "ih", "ou", "ee", "oh", "blink", "blinkLeft", "happy",
// "angry", "sad", "relaxed", "surprised", "lookUp", ...), or the group's own name when it has no
// preset. VRM 0.x presets are renamed to the 1.0 ones (a -> aa, joy -> happy, sorrow -> sad,
// fun -> relaxed, blink_l -> blinkLeft).
struct Expression {
  std::string name;
  std::vector<ExpressionBind> binds;
};

enum class AvatarFormat : std::uint8_t { gltf, vrm0, vrm1 };

struct Avatar {
  std::vector<AvatarNode> nodes;
  std::vector<Skin> skins;
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<ImageRgba8> images;
  std::vector<Animation> animations;
  AvatarFormat format = AvatarFormat::gltf;
  std::vector<HumanoidBone> humanoid;   // empty unless the file declares one (VRM)
  std::vector<Expression> expressions;  // empty unless the file declares them (VRM)
  std::string source;                   // file name, for error messages

  // Index of the node named `name` (first match), or kNone.
  int find_node(std::string_view name) const;
  // Index of the animation named `name`, or kNone.
  int find_animation(std::string_view name) const;
};

// Loads a .glb or .gltf file. Errors: io (unreadable), syntax (not glTF JSON/GLB), out_of_bounds
// (an accessor or view outside its buffer), bad_value (a count or index that does not fit),
// unsupported (a required extension, a primitive mode other than triangles, a component type the
// attribute may not have; the message names it).
Result<Avatar> load_avatar(const std::filesystem::path& file, const AvatarLimits& limits = {});

// Same from bytes in memory (GLB or JSON with embedded buffers); `name` is used in messages.
Result<Avatar> load_avatar_from_memory(std::span<const std::uint8_t> bytes, std::string_view name,
                                       const AvatarLimits& limits = {});

}  // namespace signcom::render
