#pragma once
// Decoding of one fragment's payload: `frame_count` frames of one body part of one sequence.
// The payload is self-describing (a small codec header, then Draco buffers); the pack's fragment
// table adds page alignment and the xxHash3 checksum around it. Decoding is safe on arbitrary
// bytes: every count and size is checked before use, and distinct error codes tell a bad header
// (bad_magic / bad_version), truncation (truncated), a layout that does not match what the caller
// expects (mismatch) and a payload Draco refuses (decode).
// The encoder lives in dbtool (signcom::packer): decompression never includes compression.

#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/error.h"

namespace signcom::pack {

// Caller-owned output buffers for one decoded fragment. The counts state what the caller expects
// (from the pack's skeleton and sequence tables); decode_fragment refuses a payload that disagrees.
struct FragmentView {
  std::uint32_t frame_count = 0;
  std::uint16_t joint_count = 0;       // joints of the part (0 for Face)
  std::uint16_t translated_count = 0;  // joints of the part with animated translation (the root)
  std::uint16_t marker_count = 0;      // Face part only
  std::span<glm::quat> rotations;      // frame-major: [f * joint_count + j]
  std::span<glm::vec3> translations;   // [f * translated_count + k]
  std::span<glm::vec3> markers;        // [f * marker_count + m]
  std::span<std::uint8_t> marker_valid;  // [f * marker_count + m], 1 = valid
};

Result<void> decode_fragment(std::span<const std::byte> payload, const FragmentView& out);

}  // namespace signcom::pack
