#pragma once
// Body parts (the paper's sub-skeletons, section 4.3). Every joint belongs to exactly one leaf part;
// UpperBody is a group of leaf parts, usable in queries and masks but never stored per joint.

#include <cstdint>
#include <optional>
#include <string_view>

namespace signcom {

enum class BodyPart : std::uint8_t {
  LowerBody = 0,  // root (hips, root translation), legs
  Spine,
  Head,        // neck, head, eyes
  RightUpper,  // right clavicle, arm, forearm, hand (wrist)
  RightFingers,
  LeftUpper,
  LeftFingers,
  Face,  // face markers (no joints)
  Count
};

inline constexpr int kBodyPartCount = static_cast<int>(BodyPart::Count);

// A set of leaf parts, bit i = BodyPart(i).
using PartMask = std::uint16_t;

constexpr PartMask part_bit(BodyPart p) {
  return static_cast<PartMask>(1u << static_cast<unsigned>(p));
}

inline constexpr PartMask kUpperBodyMask = part_bit(BodyPart::Spine) | part_bit(BodyPart::Head) |
                                           part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers) |
                                           part_bit(BodyPart::LeftUpper) | part_bit(BodyPart::LeftFingers);
inline constexpr PartMask kAllPartsMask = static_cast<PartMask>((1u << kBodyPartCount) - 1u);

// "LowerBody", "Spine", ... for a leaf part.
std::string_view to_string(BodyPart p);

// Parses a leaf part name or the group "UpperBody" (and "All") into a mask; nullopt when unknown.
// Names are matched exactly, as the manifest and the CLI spell them.
std::optional<PartMask> parse_part_mask(std::string_view name);

// Parses a leaf part name only.
std::optional<BodyPart> parse_body_part(std::string_view name);

}  // namespace signcom
