#include "signcom/core/skeleton.h"

#include <cassert>
#include <cmath>

namespace signcom {

int Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

bool Skeleton::is_valid() const {
  const std::size_t n = names.size();
  if (parents.size() != n || offsets.size() != n || parts.size() != n) return false;
  if (n == 0) return end_sites.empty();
  if (parents[0] != kNoParent) return false;
  for (std::size_t i = 1; i < n; ++i)
    if (parents[i] < 0 || static_cast<std::size_t>(parents[i]) >= i) return false;
  for (const EndSite& e : end_sites)
    if (e.parent < 0 || static_cast<std::size_t>(e.parent) >= n) return false;
  return true;
}

bool Skeleton::same_hierarchy(const Skeleton& other, float offset_tolerance) const {
  if (names != other.names || parents != other.parents) return false;
  if (end_sites.size() != other.end_sites.size()) return false;
  for (std::size_t i = 0; i < offsets.size(); ++i)
    if (glm::length(offsets[i] - other.offsets[i]) > offset_tolerance) return false;
  for (std::size_t i = 0; i < end_sites.size(); ++i)
    if (end_sites[i].parent != other.end_sites[i].parent) return false;
  return true;
}

void model_space_positions(const Skeleton& skeleton, std::span<const glm::quat> local_rotations,
                           std::span<const glm::vec3> local_translations, std::span<glm::vec3> out) {
  const std::size_t n = skeleton.joint_count();
  assert(local_rotations.size() >= n && local_translations.size() >= n);
  assert(out.size() >= n + skeleton.end_sites.size());
  // Offline tools (verify, export) call this; the player's frame loop has its own job without
  // allocation.
  std::vector<glm::quat> model_rot(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int p = skeleton.parents[i];
    if (p < 0) {
      model_rot[i] = local_rotations[i];
      out[i] = local_translations[i];
    } else {
      model_rot[i] = model_rot[p] * local_rotations[i];
      out[i] = out[p] + model_rot[p] * local_translations[i];
    }
  }
  for (std::size_t e = 0; e < skeleton.end_sites.size(); ++e) {
    const auto& site = skeleton.end_sites[e];
    out[n + e] = out[site.parent] + model_rot[site.parent] * site.offset;
  }
}

}  // namespace signcom
