#pragma once
// A joint hierarchy with its bind pose, shared by the importers, the pack and the player.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/body_part.h"

namespace signcom {

inline constexpr std::int16_t kNoParent = -1;

// Joints are stored parents first: parents[i] < i for every joint but the root (parents[0] == -1).
// offsets[i] is the joint's translation from its parent in the bind pose, in the source's units
// (centimetres for BVH exported by most tools; the manifest states the unit). End sites are the
// leaf points BVH writes as "End Site" (fingertips, head top): not animated, kept so that model-space
// errors can be measured at the tips.
struct Skeleton {
  struct EndSite {
    std::int16_t parent = kNoParent;
    glm::vec3 offset{0.0f};
  };

  std::vector<std::string> names;
  std::vector<std::int16_t> parents;
  std::vector<glm::vec3> offsets;
  std::vector<BodyPart> parts;  // one leaf part per joint; LowerBody until assigned
  std::vector<EndSite> end_sites;

  std::size_t joint_count() const { return names.size(); }

  // Index of the joint named `name`, or -1.
  int find(std::string_view name) const;

  // True when the arrays agree in size and parents[i] < i for all i > 0, parents[0] == -1.
  bool is_valid() const;

  // Same names, parents and end-site structure (offsets may differ within `offset_tolerance`).
  bool same_hierarchy(const Skeleton& other, float offset_tolerance) const;
};

// Model-space positions of all joints followed by all end sites, from local rotations and
// translations (one per joint). `out` must hold joint_count() + end_sites.size() entries.
void model_space_positions(const Skeleton& skeleton, std::span<const glm::quat> local_rotations,
                           std::span<const glm::vec3> local_translations, std::span<glm::vec3> out);

}  // namespace signcom
