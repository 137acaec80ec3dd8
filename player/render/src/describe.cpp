#include "signcom/render/describe.h"

#include <cmath>
#include <sstream>

#include <glm/gtc/quaternion.hpp>

#include "signcom/render/face_binding.h"
#include "signcom/render/humanoid.h"
#include "signcom/render/pose.h"
#include "signcom/render/retarget.h"

namespace signcom::render {
namespace {

std::string_view format_name(AvatarFormat f) {
  switch (f) {
    case AvatarFormat::gltf:
      return "glTF 2.0";
    case AvatarFormat::vrm0:
      return "VRM 0.x";
    case AvatarFormat::vrm1:
      return "VRM 1.0";
  }
  return "?";
}

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  const double rounded = std::round(v * std::pow(10.0, digits)) / std::pow(10.0, digits);
  o << (rounded == 0.0 ? 0.0 : rounded);  // no "-0.00"
  return o.str();
}

}  // namespace

std::string describe_avatar(const Avatar& avatar, const Skeleton* corpus,
                            std::span<const std::string> face_names) {
  std::ostringstream o;
  std::size_t targets = 0;
  for (const Mesh& m : avatar.meshes) targets += m.target_count();
  o << "avatar: " << avatar.source << '\n'
    << "format: " << format_name(avatar.format) << ", " << avatar.nodes.size() << " nodes, "
    << avatar.skins.size() << " skins, " << avatar.meshes.size() << " meshes, " << targets
    << " morph targets, " << avatar.expressions.size() << " expressions\n";
  const HumanoidMap h = find_humanoid(avatar);
  o << "bones (by " << convention_name(h.convention) << "): " << h.bones.size() << " of "
    << canonical_bones().size() << " found"
    << (h.has_signing_core() ? "" : "; NOT a signer: it lacks hips, head, an upper arm or a forearm") << '\n';
  for (const HumanoidMap::Bone& b : h.bones)
    o << "  " << b.canonical << " = " << avatar.nodes[static_cast<std::size_t>(b.node)].name << '\n';
  o << "missing:";
  for (const std::string& m : h.missing) o << ' ' << m;
  o << (h.missing.empty() ? " none\n" : "\n");
  AvatarPose rest = AvatarPose::rest(avatar);
  std::vector<glm::mat4> world(avatar.nodes.size());
  world_matrices(avatar, rest, world);
  std::vector<glm::vec3> pos(world.size());
  for (std::size_t i = 0; i < world.size(); ++i) pos[i] = glm::vec3(world[i][3]);
  const BodyFrame f = body_frame(h, pos);
  if (f.from_skeleton) {
    o << "facing: (" << fixed(f.forward.x, 2) << ", " << fixed(f.forward.y, 2) << ", "
      << fixed(f.forward.z, 2) << "); hips at " << fixed(f.hips.y, 3) << " m, head at " << fixed(f.head.y, 3)
      << " m, shoulder width " << fixed(f.shoulder_width, 3) << " m\n";
  } else {
    o << "facing: unknown (no left/right pair of arms, shoulders or thighs): +Z assumed\n";
  }
  if (corpus != nullptr) {
    auto map = RigMap::guess(*corpus, avatar);
    if (!map) {
      o << "corpus: " << map.error().to_string() << '\n';
    } else {
      auto r = Retargeter::create(*corpus, avatar, *map);
      if (!r) {
        o << "corpus: " << r.error().to_string() << '\n';
      } else {
        o << "corpus: " << r->report().mapped.size() << " of " << corpus->joint_count()
          << " joints mapped, facing turned by " << fixed(r->report().facing_turn_deg, 0)
          << " deg; not shown:";
        for (const std::string& n : r->report().corpus_unmapped) o << ' ' << n;
        o << (r->report().corpus_unmapped.empty() ? " none\n" : "\n");
      }
    }
  }
  if (!face_names.empty()) {
    const FaceBinding b = FaceBinding::create(avatar, face_names);
    o << "face (by " << scheme_name(b.scheme()) << "): " << b.driven_target_count()
      << " morph targets driven by " << (face_names.size() - b.missing().size()) << " of "
      << face_names.size() << " blendshapes\n";
    for (const std::string& line : b.describe(avatar, face_names)) o << "  " << line << '\n';
    if (b.scheme() == FaceBinding::Scheme::none)
      o << "  (no morph target follows a known convention: the face keeps its rest shape)\n";
  }
  return o.str();
}

}  // namespace signcom::render
