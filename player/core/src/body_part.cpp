#include "signcom/core/body_part.h"

#include <array>

namespace signcom {
namespace {
constexpr std::array<std::string_view, kBodyPartCount> kNames = {
    "LowerBody", "Spine", "Head", "RightUpper", "RightFingers", "LeftUpper", "LeftFingers", "Face"};
}

std::string_view to_string(BodyPart p) {
  const auto i = static_cast<std::size_t>(p);
  return i < kNames.size() ? kNames[i] : std::string_view("?");
}

std::optional<BodyPart> parse_body_part(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return static_cast<BodyPart>(i);
  return std::nullopt;
}

std::optional<PartMask> parse_part_mask(std::string_view name) {
  if (name == "UpperBody") return kUpperBodyMask;
  if (name == "All") return kAllPartsMask;
  if (auto p = parse_body_part(name)) return part_bit(*p);
  return std::nullopt;
}

}  // namespace signcom
