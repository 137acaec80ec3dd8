#pragma once
// Mesh primitives for the sample avatar: triangle lists with per-vertex skin data, built from
// simple shapes (tubes lofted through rings, capsules, superellipsoids, sphere bands). Positions
// are in model space, centimetres; triangles wind counter-clockwise seen from outside.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace signcom::synth::mesh {

// Vertex data of one glTF primitive. joints/weights are filled by the skinning helpers
// (mesh_skinning.h); until then they are empty.
struct Primitive {
  std::string material;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<std::array<std::uint16_t, 4>> joints;
  std::vector<std::array<float, 4>> weights;
  std::vector<std::uint32_t> indices;

  std::size_t triangle_count() const { return indices.size() / 3; }
  std::uint32_t add_vertex(const glm::vec3& p);
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c);
  // Appends `other` (positions, indices and, where both have them, skin data).
  void append(const Primitive& other);
  // Reverses every triangle's winding (for shapes seen from inside).
  void flip_winding();
};

// Area-weighted vertex normals of `positions` under `indices` (unit length; +Z for isolated vertices).
void compute_normals(std::span<const glm::vec3> positions, std::span<const std::uint32_t> indices,
                     std::vector<glm::vec3>& normals);

// One cross-section of a lofted tube: an ellipse (superellipse of exponent `exponent`, 2 = ellipse)
// centred at `centre` in the plane spanned by unit vectors `u` and `v`, half-axes `ru`, `rv`.
struct Ring {
  glm::vec3 centre;
  glm::vec3 u;
  glm::vec3 v;
  float ru;
  float rv;
  float exponent = 2.0f;
};

// A closed tube through `rings` (at least two) with `around` vertices per ring. The tube's axis runs
// from the first ring to the last; the outside is the side cross(u, v) x (axis) faces, i.e. rings
// must have cross(u, v) along the direction of travel. An end whose cap depth is >= 0 is closed
// with a fan to a vertex at the end ring's centre pushed that far outward along the axis; a
// negative depth leaves the end open. Normals are computed from the triangles.
Primitive loft(std::span<const Ring> rings, int around, float cap_start_depth, float cap_end_depth);

// A tapered capsule from `a` (radius ra) to `b` (radius rb) with hemispherical-ish ends.
Primitive capsule(const glm::vec3& a, const glm::vec3& b, float ra, float rb, int around, int along);

// A superellipsoid |x/rx|^e + |y/ry|^e + |z/rz|^e = 1 (e = 2: an ellipsoid), `stacks` x `slices`.
Primitive superellipsoid(const glm::vec3& centre, const glm::vec3& radii, float exponent, int stacks,
                         int slices);

// The band of a sphere around +Z between polar angles theta0 < theta1 (radians, 0 = the +Z pole).
Primitive sphere_band(const glm::vec3& centre, float radius, float theta0, float theta1, int stacks,
                      int slices);

}  // namespace signcom::synth::mesh
