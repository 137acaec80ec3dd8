// libFuzzer target: one fragment payload. The first 8 bytes choose the shape the caller expects
// (u32 frame_count, u16 joint_count, u8 translated_count, u8 marker_count, kept small), the rest is
// the payload handed to signcom::pack::decode_fragment. Nothing may crash; on success every
// rotation must be finite.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "signcom/pack/fragment_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace signcom::pack;
  if (size < 8) return 0;
  FragmentView view;
  // Small shapes, so that the buffers stay small and the payload's own header is what gets tested.
  view.frame_count = (static_cast<std::uint32_t>(data[0]) | static_cast<std::uint32_t>(data[1]) << 8) % 1025;
  view.joint_count = static_cast<std::uint16_t>(data[2] % 65);
  view.translated_count = static_cast<std::uint16_t>(data[3] % 3);
  view.marker_count = static_cast<std::uint16_t>(data[4] % 65);
  // Byte 5, bit 0: hand out buffers one element short, to test the span-size checks.
  const bool short_buffers = (data[5] & 1) != 0;
  const std::size_t frames = view.frame_count;
  auto n = [&](std::size_t count) {
    const std::size_t want = frames * count;
    return short_buffers && want > 0 ? want - 1 : want;
  };
  std::vector<glm::quat> rotations(n(view.joint_count));
  std::vector<glm::vec3> translations(n(view.translated_count));
  std::vector<glm::vec3> markers(n(view.marker_count));
  std::vector<std::uint8_t> valid(n(view.marker_count));
  view.rotations = rotations;
  view.translations = translations;
  view.markers = markers;
  view.marker_valid = valid;
  const std::span<const std::byte> payload(reinterpret_cast<const std::byte*>(data + 8), size - 8);
  auto result = decode_fragment(payload, view);
  if (result && short_buffers && frames > 0 &&
      (view.joint_count + view.translated_count + view.marker_count) > 0)
    std::abort();  // too-small buffers must be refused
  if (result)
    for (const glm::quat& q : rotations)
      if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        std::abort();
  return 0;
}
