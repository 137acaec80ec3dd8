// The sample avatar's head: the face rig's neutral skin meshed on a latitude-longitude grid around
// the rig's ray centre (denser toward the face), with the lips cut apart along the mouth line; the
// mouth cavity; brows lying on the skin; eyeballs; a hair cap. Morph targets are the face rig's
// deformation at weight 1 of each ARKit blendshape, minus the neutral.

#include <cassert>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "avatar_parts.h"
#include "signcom/synth/face_rig.h"

namespace signcom::synth::avatar {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr int kColumns = 112;  // around the head
constexpr int kRows = 84;      // pole to pole

glm::vec3 direction(float azimuth, float elevation) {
  return {std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
          std::cos(elevation) * std::cos(azimuth)};
}

glm::vec3 skin_point(float azimuth, float elevation) {
  return face_surface_point(face_layout().ray_centre + direction(azimuth, elevation));
}

glm::vec3 skin_normal(const glm::vec3& p) {
  constexpr float h = 0.01f;
  const glm::vec3 g{
      face_surface_distance(p + glm::vec3(h, 0, 0)) - face_surface_distance(p - glm::vec3(h, 0, 0)),
      face_surface_distance(p + glm::vec3(0, h, 0)) - face_surface_distance(p - glm::vec3(0, h, 0)),
      face_surface_distance(p + glm::vec3(0, 0, h)) - face_surface_distance(p - glm::vec3(0, 0, h))};
  return glm::normalize(g);
}

// Column azimuths, denser at the front (azimuth 0 faces +Z).
float column_azimuth(int i) {
  const float t = -1.0f + 2.0f * static_cast<float>(i) / kColumns;
  return kPi * (0.45f * t + 0.55f * t * t * t);
}

// Row elevations for rows 1 .. kRows - 1, denser around the eyes and mouth; the row nearest the
// mouth line is moved onto it.
std::vector<float> row_elevations(int& mouth_row) {
  std::vector<float> e(kRows + 1);
  for (int j = 0; j <= kRows; ++j) {
    const float s = -1.0f + 2.0f * static_cast<float>(j) / kRows;
    e[static_cast<std::size_t>(j)] = 0.5f * kPi * (0.55f * s + 0.45f * s * s * s);
  }
  const float em = face_layout().mouth_elevation;
  mouth_row = 1;
  for (int j = 1; j < kRows; ++j) {
    if (std::abs(e[static_cast<std::size_t>(j)] - em) < std::abs(e[static_cast<std::size_t>(mouth_row)] - em))
      mouth_row = j;
  }
  e[static_cast<std::size_t>(mouth_row)] = em;
  return e;
}

mesh::Primitive face_skin() {
  const FaceLayout& layout = face_layout();
  int mouth_row = 0;
  const std::vector<float> elev = row_elevations(mouth_row);
  mesh::Primitive skin;
  skin.material = "skin";
  const auto n = static_cast<std::uint32_t>(kColumns);
  for (int j = 1; j < kRows; ++j) {
    for (int i = 0; i < kColumns; ++i)
      skin.add_vertex(skin_point(column_azimuth(i), elev[static_cast<std::size_t>(j)]));
  }
  auto index = [n](int i, int j) {
    return static_cast<std::uint32_t>(j - 1) * n + static_cast<std::uint32_t>(i) % n;
  };
  // The mouth: vertices of the mouth row inside the mouth get an upper copy (the row's own vertex,
  // moved up by the lip gap) and a lower copy; the corners stay shared.
  std::vector<std::uint32_t> lower_copy(n);
  for (int i = 0; i < kColumns; ++i) {
    const std::uint32_t v = index(i, mouth_row);
    lower_copy[static_cast<std::size_t>(i)] = v;
    const glm::vec3 p = skin.positions[v];
    if (std::abs(p.x) < layout.mouth_half_width && p.z > layout.ray_centre.z) {
      const float a = column_azimuth(i);
      skin.positions[v] = skin_point(a, layout.mouth_elevation + layout.lip_gap);
      lower_copy[static_cast<std::size_t>(i)] =
          skin.add_vertex(skin_point(a, layout.mouth_elevation - layout.lip_gap));
    }
  }
  const std::uint32_t south = skin.add_vertex(skin_point(0.0f, -0.5f * kPi));
  const std::uint32_t north = skin.add_vertex(skin_point(0.0f, 0.5f * kPi));
  for (int j = 1; j + 1 < kRows; ++j) {
    for (int i = 0; i < kColumns; ++i) {
      // Above the mouth row the band uses the row's upper copies (its own vertices), below it the
      // lower copies.
      const std::uint32_t a = index(i, j);
      const std::uint32_t b = index(i + 1, j);
      const std::uint32_t c0 = index(i, j + 1);
      const std::uint32_t d0 = index(i + 1, j + 1);
      const std::uint32_t c = j + 1 == mouth_row ? lower_copy[static_cast<std::size_t>(i)] : c0;
      const std::uint32_t d =
          j + 1 == mouth_row ? lower_copy[static_cast<std::size_t>((i + 1) % kColumns)] : d0;
      skin.add_triangle(a, b, c);
      skin.add_triangle(b, d, c);
    }
  }
  for (int i = 0; i < kColumns; ++i) {
    skin.add_triangle(south, index(i + 1, 1), index(i, 1));
    skin.add_triangle(index(i, kRows - 1), index(i + 1, kRows - 1), north);
  }
  mesh::compute_normals(skin.positions, skin.indices, skin.normals);
  return skin;
}

// Upper eyelids: for each eye a skin-coloured shell on a sphere just inside the eyeball (hidden by
// it in the neutral face, whichever way the eye turns), over the upper part of the eye. The face
// rig's blink pushes points near the eye onto its lid sphere outside the eyeball and rotates them
// down about the eye's horizontal axis, so at eyeBlink = 1 the shell covers the eye in one smooth
// curve down to the raised lower lid (without it the skin above the eye, which hugs the eyeball,
// leaves the outer part of the eye open under a crumpled fold). Under the linear morph target the
// shell stays hidden inside the eyeball until the weight nears 1 (about 0.9), then closes the eye.
mesh::Primitive eyelids() {
  const FaceLayout& layout = face_layout();
  constexpr int kAcross = 24;          // columns across the eye
  constexpr int kUp = 24;              // rows from the lid's edge up to its top
  constexpr float kInset = 0.05f;      // eyeball radius minus shell radius (cm)
  constexpr float kHalfWidth = 1.15f;  // columns span +-kHalfWidth radians around the eye's +Z axis
  constexpr float kEdge = 0.35f;       // elevation of the lid's edge (radians): the rig's full rotation
  constexpr float kTop = 1.5f;         // elevation of the shell's top row, where the rig stops rotating
  const float radius = layout.eye_radius - kInset;
  mesh::Primitive out;
  out.material = "skin";
  for (const glm::vec3& eye : {layout.left_eye, layout.right_eye}) {
    const auto base = static_cast<std::uint32_t>(out.positions.size());
    for (int i = 0; i <= kAcross; ++i) {
      const float lon = kHalfWidth * (-1.0f + 2.0f * static_cast<float>(i) / kAcross);
      for (int j = 0; j <= kUp; ++j) {
        const float t = static_cast<float>(j) / kUp;
        // Rows denser toward the top, where the rig's rotation falls off and stretches the lid.
        out.add_vertex(eye +
                       radius * direction(lon, kEdge + (kTop - kEdge) * (1.0f - (1.0f - t) * (1.0f - t))));
      }
    }
    const auto rows = static_cast<std::uint32_t>(kUp + 1);
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(kAcross); ++i) {
      for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(kUp); ++j) {
        const std::uint32_t a = base + i * rows + j;
        const std::uint32_t b = a + rows;
        out.add_triangle(a, b, a + 1);
        out.add_triangle(b, b + 1, a + 1);
      }
    }
  }
  mesh::compute_normals(out.positions, out.indices, out.normals);
  return out;
}

// The mouth cavity: an ellipsoid around the mouth line's ray, seen from inside.
mesh::Primitive mouth_cavity() {
  const FaceLayout& layout = face_layout();
  const float em = layout.mouth_elevation;
  const glm::vec3 along{0.0f, std::sin(em), std::cos(em)};
  const glm::vec3 up{0.0f, std::cos(em), -std::sin(em)};
  const float lip_distance = glm::length(skin_point(0.0f, em) - layout.ray_centre);
  const glm::vec3 centre = layout.ray_centre + along * (lip_distance - 2.8f);
  mesh::Primitive bag = mesh::superellipsoid(glm::vec3(0.0f), {2.6f, 1.6f, 2.5f}, 2.0f, 12, 24);
  for (glm::vec3& p : bag.positions) p = centre + glm::vec3(1.0f, 0.0f, 0.0f) * p.x + up * p.y + along * p.z;
  bag.flip_winding();
  mesh::compute_normals(bag.positions, bag.indices, bag.normals);
  bag.material = "mouth";
  return bag;
}

// Brows: strips lying just above the skin over the brow ridges.
mesh::Primitive brows() {
  mesh::Primitive out;
  out.material = "hair";
  constexpr int kAlong = 20;
  constexpr int kAcross = 3;
  for (int s = 0; s < 2; ++s) {
    const float side = s == 0 ? 1.0f : -1.0f;
    const auto base = static_cast<std::uint32_t>(out.positions.size());
    for (int a = 0; a < kAlong; ++a) {
      const float u = static_cast<float>(a) / (kAlong - 1);
      const float x = side * (1.0f + 3.9f * u);
      const float y = 10.45f + 0.6f * std::sin(kPi * u * 0.9f);
      const float half = 0.34f * (1.0f - 0.5f * u);
      for (int b = 0; b < kAcross; ++b) {
        const float v = -1.0f + 2.0f * static_cast<float>(b) / (kAcross - 1);
        const glm::vec3 p = face_surface_point({x, y + v * half, 11.0f});
        out.add_vertex(p + skin_normal(p) * (0.1f + 0.08f * (1.0f - v * v)));
      }
    }
    for (int a = 0; a + 1 < kAlong; ++a) {
      for (int b = 0; b + 1 < kAcross; ++b) {
        const std::uint32_t i00 = base + static_cast<std::uint32_t>(a * kAcross + b);
        const std::uint32_t i10 = i00 + kAcross;
        const std::uint32_t i01 = i00 + 1;
        const std::uint32_t i11 = i10 + 1;
        if (side > 0.0f) {
          out.add_triangle(i00, i10, i01);
          out.add_triangle(i10, i11, i01);
        } else {
          out.add_triangle(i00, i01, i10);
          out.add_triangle(i10, i01, i11);
        }
      }
    }
  }
  mesh::compute_normals(out.positions, out.indices, out.normals);
  return out;
}

// Morph targets of a primitive whose positions are in Head space (centimetres).
MorphPrimitive with_targets(mesh::Primitive prim) {
  MorphPrimitive out;
  const std::size_t n = prim.positions.size();
  out.target_positions.resize(kArkitBlendshapeCount);
  out.target_normals.resize(kArkitBlendshapeCount);
  std::vector<float> weights(kArkitBlendshapeCount, 0.0f);
  std::vector<glm::vec3> moved(n);
  std::vector<glm::vec3> moved_normals;
  for (int k = 0; k < kArkitBlendshapeCount; ++k) {
    weights.assign(kArkitBlendshapeCount, 0.0f);
    weights[static_cast<std::size_t>(k)] = 1.0f;
    auto& dp = out.target_positions[static_cast<std::size_t>(k)];
    auto& dn = out.target_normals[static_cast<std::size_t>(k)];
    dp.resize(n);
    dn.assign(n, glm::vec3(0.0f));
    bool any = false;
    for (std::size_t v = 0; v < n; ++v) {
      moved[v] = deform_face_point(prim.positions[v], weights);
      dp[v] = moved[v] - prim.positions[v];
      any = any || dp[v] != glm::vec3(0.0f);
    }
    if (!any) continue;
    mesh::compute_normals(moved, prim.indices, moved_normals);
    for (std::size_t v = 0; v < n; ++v) dn[v] = moved_normals[v] - prim.normals[v];
  }
  out.prim = std::move(prim);
  return out;
}

}  // namespace

std::uint16_t joint_index(const Skeleton& skeleton, std::string_view name) {
  const int j = skeleton.find(name);
  assert(j >= 0);
  return static_cast<std::uint16_t>(j);
}

MeshPart build_head(const Skeleton& skeleton, const mesh::Bones& bones) {
  const std::uint16_t head = joint_index(skeleton, "Head");
  const glm::vec3 origin = bones.head[head];
  MeshPart part;
  part.name = "SignerHead";
  mesh::Primitive skin = face_skin();
  skin.append(eyelids());
  for (mesh::Primitive prim : {std::move(skin), mouth_cavity(), brows()}) {
    MorphPrimitive m = with_targets(std::move(prim));
    for (glm::vec3& p : m.prim.positions) p += origin;
    mesh::skin_rigid(m.prim, head);
    part.morph_primitives.push_back(std::move(m));
  }
  return part;
}

MeshPart build_eyes(const Skeleton& skeleton, const mesh::Bones& bones) {
  MeshPart part;
  part.name = "SignerEyes";
  const float r = face_layout().eye_radius;
  struct Band {
    const char* material;
    float theta0, theta1;
    int stacks;
  };
  constexpr Band kBands[] = {{"pupil", 0.0f, 0.2f, 3}, {"iris", 0.2f, 0.5f, 4}, {"sclera", 0.5f, kPi, 14}};
  for (const Band& band : kBands) {
    mesh::Primitive prim;
    prim.material = band.material;
    for (const char* eye : {"LeftEye", "RightEye"}) {
      const std::uint16_t j = joint_index(skeleton, eye);
      mesh::Primitive p = mesh::sphere_band(bones.head[j], r, band.theta0, band.theta1, band.stacks, 24);
      mesh::skin_rigid(p, j);
      if (prim.positions.empty()) {
        prim.positions = p.positions;
        prim.normals = p.normals;
        prim.joints = p.joints;
        prim.weights = p.weights;
        prim.indices = p.indices;
      } else {
        prim.append(p);
      }
    }
    part.primitives.push_back(std::move(prim));
  }
  return part;
}

MeshPart build_hair(const Skeleton& skeleton, const mesh::Bones& bones) {
  const std::uint16_t head = joint_index(skeleton, "Head");
  const glm::vec3 origin = bones.head[head];
  const glm::vec3 centre = face_layout().ray_centre;
  // Hairline elevation by |azimuth|: high on the forehead, above the ears, low at the nape.
  constexpr float kLine[][2] = {{0.0f, 0.68f},  {0.8f, 0.62f}, {1.25f, 0.42f},
                                {1.75f, 0.36f}, {2.3f, 0.0f},  {kPi, -0.45f}};
  auto hairline = [&](float azimuth) {
    const float a = std::abs(azimuth);
    for (std::size_t k = 0; k + 1 < std::size(kLine); ++k) {
      if (a <= kLine[k + 1][0]) {
        const float t = (a - kLine[k][0]) / (kLine[k + 1][0] - kLine[k][0]);
        const float s = t * t * (3.0f - 2.0f * t);
        return kLine[k][1] + (kLine[k + 1][1] - kLine[k][1]) * s;
      }
    }
    return kLine[std::size(kLine) - 1][1];
  };
  constexpr int kAround = 96;
  constexpr int kUp = 22;
  mesh::Primitive hair;
  hair.material = "hair";
  for (int j = 0; j < kUp; ++j) {
    const float f = static_cast<float>(j) / kUp;
    for (int i = 0; i < kAround; ++i) {
      const float a = -kPi + 2.0f * kPi * static_cast<float>(i) / kAround;
      const float e0 = hairline(a);
      const float e = e0 + (0.5f * kPi - e0) * f;
      const glm::vec3 d = direction(a, e);
      const glm::vec3 p = face_surface_point(centre + d);
      // A full, rounded volume of hair (it makes the head read larger, as in a stylised figure).
      const float thickness = 0.3f + 1.8f * (f < 0.25f ? f / 0.25f : 1.0f) + 1.6f * std::sin(0.5f * kPi * f);
      hair.add_vertex(p + d * thickness + origin);
    }
  }
  const glm::vec3 top = face_surface_point(centre + glm::vec3(0.0f, 1.0f, 0.0f));
  const std::uint32_t pole = hair.add_vertex(top + glm::vec3(0.0f, 3.7f, 0.0f) + origin);
  const auto n = static_cast<std::uint32_t>(kAround);
  for (std::uint32_t j = 0; j + 1 < kUp; ++j) {
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t a = j * n + i;
      const std::uint32_t b = j * n + (i + 1) % n;
      const std::uint32_t c = (j + 1) * n + i;
      const std::uint32_t d = (j + 1) * n + (i + 1) % n;
      hair.add_triangle(a, b, c);
      hair.add_triangle(b, d, c);
    }
  }
  for (std::uint32_t i = 0; i < n; ++i)
    hair.add_triangle((kUp - 1) * n + i, (kUp - 1) * n + (i + 1) % n, pole);
  mesh::compute_normals(hair.positions, hair.indices, hair.normals);
  mesh::skin_rigid(hair, head);
  MeshPart part;
  part.name = "SignerHair";
  part.primitives.push_back(std::move(hair));
  return part;
}

}  // namespace signcom::synth::avatar
