#pragma once
// The sample signer's parametric face, shared by `synth avatar` (morph targets) and `synth corpus`
// (43 face markers). Points are in the Head joint's space (centimetres, Y up, face toward +Z).
// deform_face_point is NOT linear in the weights (jaw rotation about a hinge, lip roll, skin
// sliding over the skull), so that the glTF morph targets (linear deltas at weight 1) and the
// markers differ as a real face and a blendshape rig do.

#include <array>
#include <span>
#include <string_view>

#include <glm/vec3.hpp>

namespace signcom::synth {

inline constexpr int kArkitBlendshapeCount = 52;

// The 52 ARKit blendshape names in Apple's order (eyeBlinkLeft ... tongueOut).
std::span<const std::string_view> arkit_blendshape_names();

struct FaceMarkerSite {
  std::string_view name;  // e.g. "UpperNose" (the reference marker), "BrowInnerL", "LipCornerR"
  glm::vec3 neutral;      // position in Head space on the neutral face
};

// The 43 marker sites; the first is the upper-nose reference "UpperNose".
std::span<const FaceMarkerSite> face_marker_sites();

// Where the neutral face's parts are, for the mesh builder of `synth avatar` and for tests.
// The skin is the zero set of face_surface_distance; it is star-shaped around `ray_centre`, and the
// mouth opening lies on the cone of rays from `ray_centre` at elevation `mouth_elevation` (radians,
// elevation = atan2(y - c.y, hypot(x - c.x, z - c.z))): points with a smaller elevation belong to the
// lower lip and jaw. Skin vertices of the upper lip edge should sit at mouth_elevation + lip_gap and
// those of the lower lip edge at mouth_elevation - lip_gap, within mouth_half_width (cm, |x|) of the
// centre line. Eye centres equal the skeleton's LeftEye/RightEye offsets from Head.
struct FaceLayout {
  glm::vec3 ray_centre;
  float mouth_elevation;
  float lip_gap;
  float mouth_half_width;
  glm::vec3 left_eye;
  glm::vec3 right_eye;
  float eye_radius;
  glm::vec3 jaw_hinge;  // a point on the jaw's hinge axis (the axis is +X)
};
const FaceLayout& face_layout();

// Signed distance (cm, approximately Euclidean near the surface) from `p` to the neutral skin:
// negative inside the head.
float face_surface_distance(const glm::vec3& p);

// The point where the ray from face_layout().ray_centre toward `toward` leaves the neutral skin
// (the outermost crossing).
glm::vec3 face_surface_point(const glm::vec3& toward);

// Position of the neutral face point `p` under blendshape `weights` (kArkitBlendshapeCount values
// in [0, 1], ARKit order; missing values count as 0 and values are clamped to [0, 1]). Points of the
// skin stay on or near the skin; points inside the head (the mouth cavity) follow the lips and jaw.
glm::vec3 deform_face_point(const glm::vec3& p, std::span<const float> weights);

}  // namespace signcom::synth
