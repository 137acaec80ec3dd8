#pragma once
// Encoding of one fragment (one body part, a block of frames) into the payload that
// signcom::pack::decode_fragment reads. Rotations are made hemisphere-continuous, then Draco-encoded
// as one joint-major generic attribute of the part; animated translations and face markers are
// attributes of their own.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/error.h"

namespace signcom::packer {

struct FragmentSource {
  std::uint32_t frame_count = 0;
  std::uint16_t joint_count = 0;
  std::uint16_t translated_count = 0;
  std::uint16_t marker_count = 0;
  std::span<const glm::quat> rotations;      // [f * joint_count + j]
  std::span<const glm::vec3> translations;   // [f * translated_count + k]
  std::span<const glm::vec3> markers;        // [f * marker_count + m]
  std::span<const std::uint8_t> marker_valid;
};

struct CodecOptions {
  int rotation_bits = 14;  // quantisation of rotation components
  int position_bits = 16;  // quantisation of translations and markers
};

Result<std::vector<std::byte>> encode_fragment(const FragmentSource& source, const CodecOptions& options);

}  // namespace signcom::packer
