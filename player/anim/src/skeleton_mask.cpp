#include "signcom/anim/skeleton_mask.h"

#include <bit>
#include <cassert>

namespace signcom::anim {

SkeletonMasks::SkeletonMasks(const Skeleton& skeleton) : parts_(skeleton.parts) {
  assert(skeleton.is_valid());
  joints_.reserve(parts_.size());
  for (int p = 0; p < kBodyPartCount; ++p) {
    first_[static_cast<std::size_t>(p)] = static_cast<std::uint32_t>(joints_.size());
    for (std::size_t j = 0; j < parts_.size(); ++j)
      if (static_cast<int>(parts_[j]) == p) joints_.push_back(static_cast<std::uint16_t>(j));
  }
  first_[kBodyPartCount] = static_cast<std::uint32_t>(joints_.size());
}

std::span<const std::uint16_t> SkeletonMasks::joints(BodyPart part) const {
  const auto p = static_cast<std::size_t>(part);
  if (p >= static_cast<std::size_t>(kBodyPartCount) || joints_.empty()) return {};
  return std::span<const std::uint16_t>(joints_).subspan(first_[p], first_[p + 1] - first_[p]);
}

std::size_t SkeletonMasks::joint_count(PartMask mask) const {
  std::size_t n = 0;
  for (int p = 0; p < kBodyPartCount; ++p)
    if (mask & part_bit(static_cast<BodyPart>(p))) n += joints(static_cast<BodyPart>(p)).size();
  return n;
}

void SkeletonMasks::fill_weights(PartMask mask, float weight, std::span<float> out) const {
  assert(out.size() == parts_.size());
  for (std::size_t j = 0; j < parts_.size(); ++j) out[j] = contains(mask, j) ? weight : 0.0f;
}

int default_priority(PartMask mask) {
  const int parts = std::popcount(static_cast<unsigned>(mask & kAllPartsMask));
  return kBodyPartCount - parts;
}

}  // namespace signcom::anim
