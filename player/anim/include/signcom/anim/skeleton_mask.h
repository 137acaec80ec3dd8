#pragma once
// Sub-skeletons of the paper (section 4.3) as joint lists and per-joint weights, built once from a
// core Skeleton whose joints have their parts assigned (Skeleton::parts).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "signcom/core/body_part.h"
#include "signcom/core/skeleton.h"

namespace signcom::anim {

class SkeletonMasks {
 public:
  SkeletonMasks() = default;
  // Lists the joints of each leaf part; `skeleton` must be valid (Skeleton::is_valid).
  explicit SkeletonMasks(const Skeleton& skeleton);

  std::size_t joint_count() const { return parts_.size(); }
  // Joints of leaf part `part` in joint-index order (empty for Face, which has markers, no joints).
  std::span<const std::uint16_t> joints(BodyPart part) const;
  // Number of joints in the parts of `mask`.
  std::size_t joint_count(PartMask mask) const;
  // True when joint `joint` belongs to a part of `mask`.
  bool contains(PartMask mask, std::size_t joint) const { return (mask & part_bit(parts_[joint])) != 0; }
  // out[j] = weight for every joint of `mask`, 0 elsewhere. out.size() must equal joint_count().
  void fill_weights(PartMask mask, float weight, std::span<float> out) const;

 private:
  std::vector<BodyPart> parts_;
  std::vector<std::uint16_t> joints_;  // grouped by part
  std::array<std::uint32_t, kBodyPartCount + 1> first_{};
};

// The default blending priority of a controller on `mask`: smaller sub-skeletons come first
// (kBodyPartCount minus the number of leaf parts in the mask).
int default_priority(PartMask mask);

}  // namespace signcom::anim
