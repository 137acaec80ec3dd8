#include "shaders.h"

namespace signcom::render::detail {

// Attributes: 0 position, 1 normal, 2 uv, 3 joints (integer), 4 weights. Joint matrices are four
// RGBA32F texels per joint (one row per joint); morph deltas are two texels per (target, vertex):
// texel (t * vertex_count + v) * 2 holds the position delta, the next one the normal delta, laid
// out row-major in a texture u_morph_width texels wide.
const char* const kAvatarVertexShader = R"(#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in uvec4 a_joints;
layout(location = 4) in vec4 a_weights;
uniform mat4 u_model;
uniform mat4 u_view_proj;
uniform bool u_skinned;
uniform sampler2D u_joint_tex;
uniform sampler2D u_morph_tex;
uniform int u_morph_count;
uniform int u_vertex_count;
uniform int u_morph_width;
uniform ivec4 u_morph_targets[16];
uniform vec4 u_morph_weights[16];
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;

mat4 joint_matrix(uint j) {
  int y = int(j);
  return mat4(texelFetch(u_joint_tex, ivec2(0, y), 0), texelFetch(u_joint_tex, ivec2(1, y), 0),
              texelFetch(u_joint_tex, ivec2(2, y), 0), texelFetch(u_joint_tex, ivec2(3, y), 0));
}

vec4 morph_texel(int index) {
  return texelFetch(u_morph_tex, ivec2(index % u_morph_width, index / u_morph_width), 0);
}

void main() {
  vec3 p = a_position;
  vec3 n = a_normal;
  for (int k = 0; k < u_morph_count; ++k) {
    int t = u_morph_targets[k / 4][k % 4];
    float w = u_morph_weights[k / 4][k % 4];
    int base = (t * u_vertex_count + gl_VertexID) * 2;
    p += w * morph_texel(base).xyz;
    n += w * morph_texel(base + 1).xyz;
  }
  mat4 m = u_model;
  if (u_skinned) {
    m = a_weights.x * joint_matrix(a_joints.x) + a_weights.y * joint_matrix(a_joints.y) +
        a_weights.z * joint_matrix(a_joints.z) + a_weights.w * joint_matrix(a_joints.w);
  }
  vec4 world = m * vec4(p, 1.0);
  v_world = world.xyz;
  v_normal = mat3(m) * n;
  v_uv = a_uv;
  gl_Position = u_view_proj * world;
}
)";

// Lighting in linear light; the result is sRGB-encoded here, so that any 8-bit UNORM target
// (FBO or window) holds display-ready values. Base-colour textures are SRGB8_ALPHA8, decoded by the
// sampler.
const char* const kAvatarFragmentShader = R"(#version 300 es
precision highp float;
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
uniform vec4 u_base_color;
uniform bool u_has_texture;
uniform sampler2D u_base_tex;
uniform mat3 u_uv_transform;  // KHR_texture_transform of the base-colour texture
uniform bool u_has_normal_tex;
uniform sampler2D u_normal_tex;  // tangent space, linear RGBA8
uniform float u_normal_scale;
uniform int u_alpha_mode;
uniform float u_alpha_cutoff;
uniform float u_roughness;
uniform vec3 u_camera_position;
out vec4 o_color;

vec3 encode_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  vec3 lo = c * 12.92;
  vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
  return mix(lo, hi, step(vec3(0.0031308), c));
}

// The tangent frame from screen-space derivatives of the position and the uv (no tangent
// attribute needed): T and B solve dp = T du + B dv over the pixel's two screen directions, scaled
// by the inverse of the larger of their lengths so that T and B keep their ratio.
vec3 perturbed_normal(vec3 n, vec3 p, vec2 uv) {
  vec3 dp1 = dFdx(p);
  vec3 dp2 = dFdy(p);
  vec2 duv1 = dFdx(uv);
  vec2 duv2 = dFdy(uv);
  vec3 dp2perp = cross(dp2, n);
  vec3 dp1perp = cross(n, dp1);
  vec3 t = dp2perp * duv1.x + dp1perp * duv2.x;
  vec3 b = dp2perp * duv1.y + dp1perp * duv2.y;
  float len = max(dot(t, t), dot(b, b));
  if (len < 1e-20) return n;
  float inv = inversesqrt(len);
  vec3 m = texture(u_normal_tex, uv).xyz * 2.0 - 1.0;
  m.xy *= u_normal_scale;
  return normalize(mat3(t * inv, b * inv, n) * m);
}

void main() {
  vec4 base = u_base_color;
  if (u_has_texture) base *= texture(u_base_tex, (u_uv_transform * vec3(v_uv, 1.0)).xy);
  if (u_alpha_mode == 1 && base.a < u_alpha_cutoff) discard;
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  if (u_has_normal_tex) n = perturbed_normal(n, v_world, v_uv);
  vec3 v = normalize(u_camera_position - v_world);
  const vec3 key_dir = normalize(vec3(-0.45, 0.65, 0.62));
  const vec3 fill_dir = normalize(vec3(0.7, 0.15, 0.5));
  float key = max(dot(n, key_dir), 0.0);
  float fill = max(dot(n, fill_dir), 0.0);
  float hemi = 0.5 + 0.5 * n.y;
  vec3 ambient = mix(vec3(0.16, 0.15, 0.15), vec3(0.34, 0.36, 0.40), hemi);
  vec3 diffuse = base.rgb * (ambient + 0.95 * key * vec3(1.0, 0.97, 0.92) + 0.30 * fill * vec3(0.85, 0.9, 1.0));
  float r = clamp(u_roughness, 0.05, 1.0);
  float shininess = clamp(2.0 / (r * r * r * r) - 2.0, 4.0, 256.0);
  vec3 h = normalize(key_dir + v);
  float spec = key > 0.0 ? pow(max(dot(n, h), 0.0), shininess) * 0.08 * (1.0 - 0.6 * r) : 0.0;
  float alpha = u_alpha_mode == 2 ? base.a : 1.0;
  o_color = vec4(encode_srgb(diffuse + vec3(spec)), alpha);
}
)";

}  // namespace signcom::render::detail
