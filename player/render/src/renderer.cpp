#include "signcom/render/renderer.h"
#include "signcom/render/humanoid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>
#include "signcom/core/strfmt.h"

#include <GLES3/gl3.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "shaders.h"

namespace signcom::render {
namespace {

struct Vertex {
  float position[3];
  float normal[3];
  float uv[2];
  std::uint16_t joints[4];
  float weights[4];
};

struct GpuPrimitive {
  GLuint vao = 0;
  GLuint vbo = 0;
  GLuint ibo = 0;
  GLuint morph_tex = 0;
  GLsizei index_count = 0;
  int vertex_count = 0;
  int morph_width = 1;
  int material = kNone;
  bool skinned = false;
  // Active morph targets of the frame being drawn (prepare() fills them).
  int morph_count = 0;
  int morph_index[detail::kMaxActiveMorphs] = {};
  float morph_weight[detail::kMaxActiveMorphs] = {};
};

// One node that carries a mesh; its primitives are the mesh's.
struct DrawNode {
  int node = kNone;
  int mesh = kNone;
  int skin = kNone;
  std::size_t first_primitive = 0;  // into State::primitives
  std::size_t primitive_count = 0;
};

struct Uniforms {
  GLint model, view_proj, skinned, joint_tex, morph_tex, morph_count, vertex_count, morph_width,
      morph_targets, morph_weights, base_color, has_texture, base_tex, alpha_mode, alpha_cutoff, roughness,
      camera_position, uv_transform, has_normal_tex, normal_tex, normal_scale;
};

// KHR_texture_transform as a 3x3 matrix on (u, v, 1): T(offset) * R(rotation) * S(scale), as the
// extension's specification writes it.
glm::mat3 uv_transform(const Material& m) {
  const float c = std::cos(m.base_uv_rotation);
  const float s = std::sin(m.base_uv_rotation);
  glm::mat3 t(1.0f);
  t[2] = glm::vec3(m.base_uv_offset, 1.0f);
  glm::mat3 r(1.0f);
  r[0] = glm::vec3(c, s, 0.0f);  // columns, as the extension's GLSL writes them
  r[1] = glm::vec3(-s, c, 0.0f);
  glm::mat3 sc(1.0f);
  sc[0][0] = m.base_uv_scale.x;
  sc[1][1] = m.base_uv_scale.y;
  return t * r * sc;
}

Result<GLuint> compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = GL_FALSE;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof(log), nullptr, log);
    glDeleteShader(s);
    return fail(ErrorCode::unsupported, type == GL_VERTEX_SHADER ? "vertex shader" : "fragment shader",
                strfmt("does not compile: {}", log));
  }
  return s;
}

glm::vec3 rest_bounds_point(const glm::mat4& m, const glm::vec3& p) {
  return glm::vec3(m * glm::vec4(p, 1.0f));
}

}  // namespace

struct Renderer::State {
  const Avatar* avatar = nullptr;
  RenderOptions options;
  GlCaps caps;
  int width = 0;
  int height = 0;
  int samples = 0;
  GLuint program = 0;
  Uniforms u{};
  GLuint fbo = 0;
  GLuint color_rbo = 0;
  GLuint depth_rbo = 0;
  GLuint resolve_fbo = 0;
  GLuint resolve_rbo = 0;
  GLuint white_tex = 0;
  GLuint zero_tex = 0;
  std::vector<GLuint> image_tex;
  std::vector<GpuPrimitive> primitives;
  std::vector<DrawNode> draws;
  std::vector<GLuint> joint_tex;  // one per skin
  std::vector<std::vector<glm::mat4>> joint_scratch;
  std::vector<glm::mat4> world;
  glm::vec3 bounds_min{0.0f};
  glm::vec3 bounds_max{0.0f};
  struct Blended {
    std::uint32_t draw;       // into draws
    std::uint32_t primitive;  // of the draw's mesh
    glm::vec3 centre;         // rest pose, world
  };
  std::vector<Blended> blend_order;  // alphaMode BLEND primitives, far to near (sort_blended)
  BodyFrame body;                    // the rest pose's facing and bones (humanoid.h)
  float head_top = 0.0f;             // highest rest vertex moved by the head or a bone under it
  bool has_head_top = false;
  glm::mat4 view_proj{1.0f};
  glm::vec3 camera_pos{0.0f};
  CameraView view;
  FrameStats stats;

  ~State() {
    if (program == 0) return;
    for (GpuPrimitive& p : primitives) {
      glDeleteVertexArrays(1, &p.vao);
      glDeleteBuffers(1, &p.vbo);
      glDeleteBuffers(1, &p.ibo);
      if (p.morph_tex != 0) glDeleteTextures(1, &p.morph_tex);
    }
    if (!joint_tex.empty()) glDeleteTextures(static_cast<GLsizei>(joint_tex.size()), joint_tex.data());
    if (!image_tex.empty()) glDeleteTextures(static_cast<GLsizei>(image_tex.size()), image_tex.data());
    glDeleteTextures(1, &white_tex);
    glDeleteTextures(1, &zero_tex);
    glDeleteFramebuffers(1, &fbo);
    glDeleteFramebuffers(1, &resolve_fbo);
    glDeleteRenderbuffers(1, &color_rbo);
    glDeleteRenderbuffers(1, &depth_rbo);
    glDeleteRenderbuffers(1, &resolve_rbo);
    glDeleteProgram(program);
  }

  Result<void> build_program() {
    auto vs = compile(GL_VERTEX_SHADER, detail::kAvatarVertexShader);
    if (!vs) return std::unexpected(vs.error());
    auto fs = compile(GL_FRAGMENT_SHADER, detail::kAvatarFragmentShader);
    if (!fs) {
      glDeleteShader(*vs);
      return std::unexpected(fs.error());
    }
    program = glCreateProgram();
    glAttachShader(program, *vs);
    glAttachShader(program, *fs);
    glLinkProgram(program);
    glDeleteShader(*vs);
    glDeleteShader(*fs);
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
      char log[2048] = {};
      glGetProgramInfoLog(program, sizeof(log), nullptr, log);
      return fail(ErrorCode::unsupported, "avatar program", strfmt("does not link: {}", log));
    }
    auto loc = [&](const char* n) { return glGetUniformLocation(program, n); };
    u = Uniforms{loc("u_model"),          loc("u_view_proj"),       loc("u_skinned"),
                 loc("u_joint_tex"),      loc("u_morph_tex"),       loc("u_morph_count"),
                 loc("u_vertex_count"),   loc("u_morph_width"),     loc("u_morph_targets"),
                 loc("u_morph_weights"),  loc("u_base_color"),      loc("u_has_texture"),
                 loc("u_base_tex"),       loc("u_alpha_mode"),      loc("u_alpha_cutoff"),
                 loc("u_roughness"),      loc("u_camera_position"), loc("u_uv_transform"),
                 loc("u_has_normal_tex"), loc("u_normal_tex"),      loc("u_normal_scale")};
    glUseProgram(program);
    glUniform1i(u.base_tex, 0);
    glUniform1i(u.joint_tex, 1);
    glUniform1i(u.morph_tex, 2);
    glUniform1i(u.normal_tex, 3);
    return {};
  }

  Result<void> build_targets() {
    samples = options.samples > 1 ? std::min(options.samples, caps.max_samples) : 0;
    if (samples < 2) samples = 0;
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &color_rbo);
    glGenRenderbuffers(1, &depth_rbo);
    glBindRenderbuffer(GL_RENDERBUFFER, color_rbo);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rbo);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH24_STENCIL8, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth_rbo);
    if (const GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER); st != GL_FRAMEBUFFER_COMPLETE) {
      return fail(ErrorCode::unsupported, "renderer",
                  strfmt("{}-sample RGBA8 FBO incomplete (0x{:x})", samples, st));
    }
    glGenFramebuffers(1, &resolve_fbo);
    glGenRenderbuffers(1, &resolve_rbo);
    glBindRenderbuffer(GL_RENDERBUFFER, resolve_rbo);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_rbo);
    return {};
  }

  GLuint make_texture(GLenum internal, int w, int h, GLenum format, GLenum type, const void* data,
                      bool filter) {
    GLuint t = 0;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal), w, h, 0, format, type, data);
    const GLint f = filter ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, f);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter ? GL_LINEAR : GL_NEAREST);
    if (filter) glGenerateMipmap(GL_TEXTURE_2D);
    return t;
  }

  Result<void> upload() {
    const Avatar& a = *avatar;
    const std::uint8_t white[4] = {255, 255, 255, 255};
    white_tex = make_texture(GL_SRGB8_ALPHA8, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, white, false);
    const float zero[4] = {0, 0, 0, 0};
    zero_tex = make_texture(GL_RGBA32F, 1, 1, GL_RGBA, GL_FLOAT, zero, false);
    for (const ImageRgba8& img : a.images) {
      if (img.width > caps.max_texture_size || img.height > caps.max_texture_size) {
        return fail(ErrorCode::unsupported, a.source,
                    strfmt("a {}x{} texture exceeds GL_MAX_TEXTURE_SIZE {}", img.width, img.height,
                           caps.max_texture_size));
      }
      // Colour is decoded from sRGB by the sampler; normal maps are data, sampled as they are.
      image_tex.push_back(make_texture(img.srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, img.width, img.height, GL_RGBA,
                                       GL_UNSIGNED_BYTE, img.pixels.data(), true));
    }
    for (const Skin& s : a.skins) {
      if (static_cast<int>(s.joints.size()) > caps.max_texture_size) {
        return fail(ErrorCode::unsupported, a.source,
                    strfmt("skin '{}' has {} joints, the joint texture holds {}", s.name, s.joints.size(),
                           caps.max_texture_size));
      }
      joint_scratch.emplace_back(std::max<std::size_t>(s.joints.size(), 1), glm::mat4(1.0f));
      joint_tex.push_back(make_texture(GL_RGBA32F, 4, static_cast<int>(joint_scratch.back().size()), GL_RGBA,
                                       GL_FLOAT, joint_scratch.back().data(), false));
    }
    // One GPU primitive per (mesh, primitive); nodes sharing a mesh share them.
    std::vector<std::size_t> mesh_first(a.meshes.size());
    for (std::size_t m = 0; m < a.meshes.size(); ++m) {
      mesh_first[m] = primitives.size();
      for (const Primitive& p : a.meshes[m].primitives) {
        auto gp = upload_primitive(p, a.meshes[m]);
        if (!gp) return std::unexpected(gp.error());
        primitives.push_back(*gp);
      }
    }
    for (std::size_t n = 0; n < a.nodes.size(); ++n) {
      const AvatarNode& node = a.nodes[n];
      if (node.mesh == kNone) continue;
      const std::size_t m = static_cast<std::size_t>(node.mesh);
      draws.push_back(
          DrawNode{static_cast<int>(n), node.mesh, node.skin, mesh_first[m], a.meshes[m].primitives.size()});
    }
    world.resize(a.nodes.size());
    return {};
  }

  Result<GpuPrimitive> upload_primitive(const Primitive& p, const Mesh& mesh) {
    GpuPrimitive g;
    const std::size_t nv = p.vertex_count();
    std::vector<Vertex> verts(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      Vertex& o = verts[v];
      std::memcpy(o.position, &p.positions[v], sizeof(o.position));
      std::memcpy(o.normal, &p.normals[v], sizeof(o.normal));
      std::memcpy(o.uv, &p.uvs[v], sizeof(o.uv));
      std::memcpy(o.joints, &p.joints[v], sizeof(o.joints));
      std::memcpy(o.weights, &p.weights[v], sizeof(o.weights));
    }
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &g.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(Vertex)), verts.data(),
                 GL_STATIC_DRAW);
    const auto stride = static_cast<GLsizei>(sizeof(Vertex));
    auto offset = [](std::size_t o) { return reinterpret_cast<const void*>(o); };
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, offset(offsetof(Vertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, offset(offsetof(Vertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, offset(offsetof(Vertex, uv)));
    glEnableVertexAttribArray(3);
    glVertexAttribIPointer(3, 4, GL_UNSIGNED_SHORT, stride, offset(offsetof(Vertex, joints)));
    glEnableVertexAttribArray(4);
    glVertexAttribPointer(4, 4, GL_FLOAT, GL_FALSE, stride, offset(offsetof(Vertex, weights)));
    glGenBuffers(1, &g.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(p.indices.size() * sizeof(std::uint32_t)),
                 p.indices.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
    g.index_count = static_cast<GLsizei>(p.indices.size());
    g.vertex_count = static_cast<int>(nv);
    g.material = p.material;
    g.skinned = p.skinned;
    const std::size_t targets = mesh.target_count();
    if (targets > 0 && nv > 0) {
      const std::size_t texels = targets * nv * 2;
      const std::size_t tex_w = static_cast<std::size_t>(std::min(caps.max_texture_size, 4096));
      const std::size_t tex_h = (texels + tex_w - 1) / tex_w;
      if (tex_h > static_cast<std::size_t>(caps.max_texture_size)) {
        return fail(ErrorCode::unsupported, strfmt("{} mesh '{}'", avatar->source, mesh.name),
                    strfmt("{} targets x {} vertices do not fit one {}-texel-wide morph texture", targets, nv,
                           tex_w));
      }
      std::vector<float> data(tex_w * tex_h * 4, 0.0f);
      for (std::size_t t = 0; t < targets; ++t) {
        for (std::size_t v = 0; v < nv; ++v) {
          const std::size_t i = (t * nv + v) * 2;
          std::memcpy(&data[i * 4], &p.morph_positions[t * nv + v], sizeof(glm::vec3));
          std::memcpy(&data[(i + 1) * 4], &p.morph_normals[t * nv + v], sizeof(glm::vec3));
        }
      }
      g.morph_tex = make_texture(GL_RGBA32F, static_cast<int>(tex_w), static_cast<int>(tex_h), GL_RGBA,
                                 GL_FLOAT, data.data(), false);
      g.morph_width = static_cast<int>(tex_w);
    }
    return g;
  }

  void compute_bounds() {
    const Avatar& a = *avatar;
    AvatarPose rest = AvatarPose::rest(a);
    world_matrices(a, rest, world);
    bounds_min = glm::vec3(std::numeric_limits<float>::max());
    bounds_max = -bounds_min;
    for (const DrawNode& d : draws) {
      const Mesh& mesh = a.meshes[static_cast<std::size_t>(d.mesh)];
      std::vector<glm::mat4> jm;
      if (d.skin != kNone) {
        jm.resize(a.skins[static_cast<std::size_t>(d.skin)].joints.size());
        joint_matrices(a, d.skin, world, jm);
      }
      for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
        const Primitive& p = mesh.primitives[pi];
        glm::vec3 sum(0.0f);
        for (std::size_t v = 0; v < p.vertex_count(); ++v) {
          glm::mat4 m = world[static_cast<std::size_t>(d.node)];
          if (p.skinned && d.skin != kNone) {
            m = glm::mat4(0.0f);
            for (int k = 0; k < 4; ++k) m += p.weights[v][k] * jm[p.joints[v][k]];
          }
          const glm::vec3 q = rest_bounds_point(m, p.positions[v]);
          bounds_min = glm::min(bounds_min, q);
          bounds_max = glm::max(bounds_max, q);
          sum += q;
        }
        const int mat = p.material;
        if (mat != kNone && a.materials[static_cast<std::size_t>(mat)].alpha_mode == AlphaMode::blend) {
          const glm::vec3 centre = p.vertex_count() > 0 ? sum / static_cast<float>(p.vertex_count()) : sum;
          blend_order.push_back(
              {static_cast<std::uint32_t>(&d - draws.data()), static_cast<std::uint32_t>(pi), centre});
        }
      }
    }
    if (draws.empty()) bounds_min = bounds_max = glm::vec3(0.0f);
    find_body();
  }

  // Blended primitives far to near from the camera, by their rest-pose centres: a fixed order for
  // a fixed camera, so that overlapping transparent parts (hair cards, eyelashes) never swap from
  // one frame to the next.
  // An insertion sort: stable (the order std::stable_sort gives) and without a buffer, so that a
  // camera that moves frame by frame re-sorts without allocating.
  void sort_blended() {
    const auto farther = [&](const Blended& x, const Blended& y) {
      return glm::length(x.centre - camera_pos) > glm::length(y.centre - camera_pos);
    };
    for (std::size_t i = 1; i < blend_order.size(); ++i) {
      const Blended b = blend_order[i];
      std::size_t j = i;
      for (; j > 0 && farther(b, blend_order[j - 1]); --j) blend_order[j] = blend_order[j - 1];
      blend_order[j] = b;
    }
  }

  // The body's facing and the top of its head, from the humanoid bones of the rest pose.
  void find_body() {
    const Avatar& a = *avatar;
    const HumanoidMap h = find_humanoid(a);
    std::vector<glm::vec3> pos(world.size());
    for (std::size_t i = 0; i < world.size(); ++i) pos[i] = glm::vec3(world[i][3]);
    body = body_frame(h, pos);
    if (!body.from_skeleton) {
      body.hips = body.neck = body.head = (bounds_min + bounds_max) * 0.5f;
      body.hips.y = bounds_min.y + 0.53f * (bounds_max.y - bounds_min.y);
      body.head.y = bounds_min.y + 0.9f * (bounds_max.y - bounds_min.y);
    }
    const int head = h.node("Head");
    has_head_top = false;
    if (head == kNone) return;
    std::vector<std::uint8_t> under(a.nodes.size(), 0);
    for (std::size_t i = 0; i < a.nodes.size(); ++i) {
      const int p = a.nodes[i].parent;
      under[i] =
          static_cast<int>(i) == head || (p != kNone && under[static_cast<std::size_t>(p)] != 0) ? 1 : 0;
    }
    for (const DrawNode& d : draws) {
      const Mesh& mesh = a.meshes[static_cast<std::size_t>(d.mesh)];
      std::vector<glm::mat4> jm;
      const Skin* skin = d.skin != kNone ? &a.skins[static_cast<std::size_t>(d.skin)] : nullptr;
      if (skin != nullptr) {
        jm.resize(skin->joints.size());
        joint_matrices(a, d.skin, world, jm);
      }
      for (const Primitive& p : mesh.primitives) {
        for (std::size_t v = 0; v < p.vertex_count(); ++v) {
          glm::mat4 m = world[static_cast<std::size_t>(d.node)];
          int owner = d.node;
          if (p.skinned && skin != nullptr) {
            m = glm::mat4(0.0f);
            int best = 0;
            for (int k = 0; k < 4; ++k) {
              m += p.weights[v][k] * jm[p.joints[v][k]];
              if (p.weights[v][k] > p.weights[v][best]) best = k;
            }
            owner = skin->joints[p.joints[v][best]];
          }
          if (owner < 0 || under[static_cast<std::size_t>(owner)] == 0) continue;
          const float y = rest_bounds_point(m, p.positions[v]).y;
          head_top = has_head_top ? std::max(head_top, y) : y;
          has_head_top = true;
        }
      }
    }
  }

  // Places the camera to show `half_height` above and below `centre` (times the margin).
  void frame(glm::vec3 centre, float half_height) {
    view = CameraView{centre, half_height};
    const CameraOptions& c = options.camera;
    const float fov = glm::radians(std::clamp(c.vertical_fov_deg, 5.0f, 120.0f));
    const float distance = half_height * c.margin / std::tan(fov * 0.5f);
    // Yaw 0 is in front of the body (BodyFrame::forward), whichever way the file faces.
    const float yaw = std::atan2(body.forward.x, body.forward.z) + glm::radians(c.yaw_deg);
    const float pitch = glm::radians(c.pitch_deg);
    const glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
    camera_pos = centre + dir * distance;
    const glm::mat4 look_at = glm::lookAt(camera_pos, centre, glm::vec3(0.0f, 1.0f, 0.0f));
    const float aspect = static_cast<float>(width) / static_cast<float>(std::max(height, 1));
    const glm::mat4 proj = glm::perspective(fov, aspect, distance * 0.05f, distance * 20.0f);
    view_proj = proj * look_at;
  }

  // The framing rule (docs/rendering.md, "Camera"): the camera faces the body's front; centred on
  // the body's axis (hips and neck); upper_body spans from 12 % below the hips to 4 % above the top
  // of the head (the vertices the head and the bones under it move, not a raised arm), face from
  // the chin to the head's top, full_body the whole rest bounds. Framing::node: the node's rest
  // position (prepare() follows it).
  CameraView framed(const CameraOptions& c) const {
    const glm::vec3 mid = (bounds_min + bounds_max) * 0.5f;
    const float height_m = std::max(bounds_max.y - bounds_min.y, 1e-3f);
    const glm::vec3 axis = 0.5f * (body.hips + body.neck);
    const float top = has_head_top ? head_top : bounds_max.y;
    switch (c.framing) {
      case CameraOptions::Framing::full_body:
        return {glm::vec3(axis.x, mid.y, axis.z), height_m * 0.5f};
      case CameraOptions::Framing::face: {
        const glm::vec3 head = body.head;
        const float half = std::max((top - head.y) * 0.62f, 0.05f * height_m);
        return {glm::vec3(head.x, head.y + 0.42f * (top - head.y), head.z), half};
      }
      case CameraOptions::Framing::node:
        if (const int n = avatar->find_node(c.node); n != kNone) {
          AvatarPose rest = AvatarPose::rest(*avatar);
          std::vector<glm::mat4> w(avatar->nodes.size());
          world_matrices(*avatar, rest, w);
          return {glm::vec3(w[static_cast<std::size_t>(n)][3]), c.node_half_height};
        }
        [[fallthrough]];
      case CameraOptions::Framing::upper_body: {
        const float bottom = body.hips.y - 0.12f * (top - body.hips.y);
        // Headroom: hair stands in front of the axis the camera is centred on, and is drawn larger.
        const float room = top + 0.04f * (top - bottom);
        return {glm::vec3(axis.x, 0.5f * (room + bottom), axis.z), 0.5f * (room - bottom)};
      }
    }
    return view;
  }

  void look(const CameraView& v) {
    frame(v.centre, v.half_height);
    sort_blended();
  }

  // Selects the active morph weights (|w| > 1e-4, the first kMaxActiveMorphs) into `g`.
  static void select_morphs(GpuPrimitive& g, const std::vector<float>& weights) {
    int n = 0;
    if (g.morph_tex != 0) {
      for (std::size_t t = 0; t < weights.size() && n < detail::kMaxActiveMorphs; ++t) {
        if (std::abs(weights[t]) > 1e-4f) {
          g.morph_index[n] = static_cast<int>(t);
          g.morph_weight[n] = weights[t];
          ++n;
        }
      }
    }
    g.morph_count = n;
  }

  void draw_primitive(const GpuPrimitive& g, bool blend_pass, bool skinned) {
    const Avatar& a = *avatar;
    static const Material kDefault{};
    const Material& mat = g.material == kNone ? kDefault : a.materials[static_cast<std::size_t>(g.material)];
    if ((mat.alpha_mode == AlphaMode::blend) != blend_pass) return;
    if (mat.double_sided) {
      glDisable(GL_CULL_FACE);
    } else {
      glEnable(GL_CULL_FACE);
    }
    glUniform4fv(u.base_color, 1, glm::value_ptr(mat.base_color));
    glActiveTexture(GL_TEXTURE0);
    const bool textured = mat.base_color_image != kNone;
    glBindTexture(GL_TEXTURE_2D,
                  textured ? image_tex[static_cast<std::size_t>(mat.base_color_image)] : white_tex);
    glUniform1i(u.has_texture, textured ? 1 : 0);
    const glm::mat3 uvt = uv_transform(mat);
    glUniformMatrix3fv(u.uv_transform, 1, GL_FALSE, glm::value_ptr(uvt));
    const bool normal_mapped = mat.normal_image != kNone;
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D,
                  normal_mapped ? image_tex[static_cast<std::size_t>(mat.normal_image)] : white_tex);
    glUniform1i(u.has_normal_tex, normal_mapped ? 1 : 0);
    glUniform1f(u.normal_scale, mat.normal_scale);
    glUniform1i(u.alpha_mode, static_cast<int>(mat.alpha_mode));
    glUniform1f(u.alpha_cutoff, mat.alpha_cutoff);
    glUniform1f(u.roughness, mat.roughness);
    glUniform1i(u.skinned, skinned && g.skinned ? 1 : 0);
    const int n = g.morph_count;
    glUniform1i(u.morph_count, n);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, n > 0 ? g.morph_tex : zero_tex);
    if (n > 0) {
      glUniform1i(u.vertex_count, g.vertex_count);
      glUniform1i(u.morph_width, g.morph_width);
      glUniform4iv(u.morph_targets, (n + 3) / 4, g.morph_index);
      glUniform4fv(u.morph_weights, (n + 3) / 4, g.morph_weight);
    }
    glBindVertexArray(g.vao);
    glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
    ++stats.draw_calls;
  }
};

Renderer::Renderer(std::unique_ptr<State> state) : state_(std::move(state)) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

Result<Renderer> Renderer::create(const Avatar& avatar, int width, int height, const RenderOptions& options) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    return fail(ErrorCode::bad_value, "renderer", strfmt("size {}x{} (expected 1..16384)", width, height));
  }
  auto s = std::make_unique<State>();
  s->avatar = &avatar;
  s->options = options;
  s->width = width;
  s->height = height;
  glGetIntegerv(GL_MAX_SAMPLES, &s->caps.max_samples);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &s->caps.max_texture_size);
  glGetIntegerv(GL_MAX_VERTEX_TEXTURE_IMAGE_UNITS, &s->caps.max_vertex_texture_units);
  GLint next = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &next);
  for (GLint i = 0; i < next; ++i) {
    const char* e = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i)));
    if (e == nullptr) continue;
    if (std::strcmp(e, "GL_EXT_color_buffer_float") == 0) s->caps.ext_color_buffer_float = true;
    if (std::strcmp(e, "GL_KHR_debug") == 0) s->caps.khr_debug = true;
  }
  if (s->caps.max_texture_size == 0) {
    return fail(ErrorCode::unsupported, "renderer",
                "no current OpenGL ES context (GL_MAX_TEXTURE_SIZE is 0)");
  }
  if (s->caps.max_vertex_texture_units < 2) {
    return fail(ErrorCode::unsupported, "renderer",
                strfmt("{} vertex texture units (2 needed for skinning and morphs)",
                       s->caps.max_vertex_texture_units));
  }
  if (auto r = s->build_program(); !r) {
    s->program = 0;
    return std::unexpected(r.error());
  }
  if (auto r = s->build_targets(); !r) return std::unexpected(r.error());
  if (auto r = s->upload(); !r) return std::unexpected(r.error());
  s->compute_bounds();
  // A camera that follows a node starts at the upper_body framing; prepare() moves it to the node.
  const bool follows = options.camera.framing == CameraOptions::Framing::node;
  s->look(s->framed(follows ? CameraOptions{} : options.camera));
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
    return fail(ErrorCode::unsupported, "renderer", strfmt("GL error 0x{:x} while uploading the avatar", e));
  }
  return Renderer(std::move(s));
}

void Renderer::set_camera(const CameraOptions& camera) {
  state_->options.camera = camera;
  const bool follows = camera.framing == CameraOptions::Framing::node;
  state_->look(state_->framed(follows ? CameraOptions{} : camera));
}

CameraView Renderer::framed_view(const CameraOptions& camera) const {
  return state_->framed(camera);
}

void Renderer::set_view(const CameraView& view) {
  state_->look(view);
}

CameraView Renderer::view() const {
  return state_->view;
}

const glm::mat4& Renderer::view_projection() const {
  return state_->view_proj;
}

void Renderer::finish() const {
  glFinish();
}

glm::vec3 Renderer::camera_position() const {
  return state_->camera_pos;
}
const GlCaps& Renderer::caps() const {
  return state_->caps;
}
const FrameStats& Renderer::last_frame() const {
  return state_->stats;
}
int Renderer::samples() const {
  return state_->samples;
}

void Renderer::draw(const AvatarPose& pose, unsigned target) {
  prepare(pose);
  submit(target);
}

void Renderer::prepare(const AvatarPose& pose) {
  State& s = *state_;
  const Avatar& a = *s.avatar;
  s.stats = FrameStats{};
  world_matrices(a, pose, s.world);
  if (s.options.camera.framing == CameraOptions::Framing::node) {
    const int n = a.find_node(s.options.camera.node);
    if (n != kNone)
      s.frame(glm::vec3(s.world[static_cast<std::size_t>(n)][3]), s.options.camera.node_half_height);
  }
  for (std::size_t k = 0; k < a.skins.size(); ++k) {
    if (a.skins[k].joints.empty()) continue;
    joint_matrices(a, static_cast<int>(k), s.world, s.joint_scratch[k]);
    s.stats.skinned_joints += static_cast<std::uint32_t>(a.skins[k].joints.size());
  }
  for (const DrawNode& d : s.draws) {
    const std::vector<float>& w = pose.weights[static_cast<std::size_t>(d.mesh)];
    for (std::size_t p = 0; p < d.primitive_count; ++p) {
      GpuPrimitive& g = s.primitives[d.first_primitive + p];
      State::select_morphs(g, w);
      s.stats.active_morph_targets += static_cast<std::uint32_t>(g.morph_count);
    }
  }
}

void Renderer::submit(unsigned target) {
  State& s = *state_;
  const Avatar& a = *s.avatar;
  s.stats.draw_calls = 0;
  glActiveTexture(GL_TEXTURE1);
  for (std::size_t k = 0; k < a.skins.size(); ++k) {
    const std::vector<glm::mat4>& jm = s.joint_scratch[k];
    if (a.skins[k].joints.empty()) continue;
    glBindTexture(GL_TEXTURE_2D, s.joint_tex[k]);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 4, static_cast<GLsizei>(jm.size()), GL_RGBA, GL_FLOAT, jm.data());
  }
  glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
  glViewport(0, 0, s.width, s.height);
  const glm::vec4& cc = s.options.clear_color;
  glClearColor(cc.r, cc.g, cc.b, cc.a);
  glClearDepthf(1.0f);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glUseProgram(s.program);
  glUniformMatrix4fv(s.u.view_proj, 1, GL_FALSE, glm::value_ptr(s.view_proj));
  glUniform3fv(s.u.camera_position, 1, glm::value_ptr(s.camera_pos));
  for (int pass = 0; pass < 2; ++pass) {
    const bool blend = pass == 1;
    if (blend) {
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
    } else {
      glDisable(GL_BLEND);
    }
    auto bind_node = [&](const DrawNode& d) {
      const bool skinned = d.skin != kNone;
      glUniformMatrix4fv(s.u.model, 1, GL_FALSE, glm::value_ptr(s.world[static_cast<std::size_t>(d.node)]));
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, skinned ? s.joint_tex[static_cast<std::size_t>(d.skin)] : s.zero_tex);
      return skinned;
    };
    if (!blend) {
      for (const DrawNode& d : s.draws) {
        const bool skinned = bind_node(d);
        for (std::size_t p = 0; p < d.primitive_count; ++p)
          s.draw_primitive(s.primitives[d.first_primitive + p], false, skinned);
      }
    } else {
      for (const State::Blended& b : s.blend_order) {
        const DrawNode& d = s.draws[b.draw];
        const bool skinned = bind_node(d);
        s.draw_primitive(s.primitives[d.first_primitive + b.primitive], true, skinned);
      }
    }
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glBindVertexArray(0);
  // Resolve: multisampled -> single-sampled RGBA8 (same format), then into the target, which may be
  // a window surface of another format.
  glBindFramebuffer(GL_READ_FRAMEBUFFER, s.fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, s.resolve_fbo);
  glBlitFramebuffer(0, 0, s.width, s.height, 0, 0, s.width, s.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, s.resolve_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
  glBlitFramebuffer(0, 0, s.width, s.height, 0, 0, s.width, s.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, target);
}

void Renderer::read_back(unsigned target, Image& out) const {
  const State& s = *state_;
  out.width = s.width;
  out.height = s.height;
  const std::size_t row = static_cast<std::size_t>(s.width) * 4;
  out.rgba.resize(row * static_cast<std::size_t>(s.height));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, target);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, s.width, s.height, GL_RGBA, GL_UNSIGNED_BYTE, out.rgba.data());
  for (int y = 0; y < s.height / 2; ++y) {
    auto* a = out.rgba.data() + static_cast<std::size_t>(y) * row;
    auto* b = out.rgba.data() + static_cast<std::size_t>(s.height - 1 - y) * row;
    std::swap_ranges(a, a + row, b);
  }
}

}  // namespace signcom::render
