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

// Position of the neutral face point `p` under blendshape `weights` (kArkitBlendshapeCount values
// in [0, 1], ARKit order).
glm::vec3 deform_face_point(const glm::vec3& p, std::span<const float> weights);

}  // namespace signcom::synth
