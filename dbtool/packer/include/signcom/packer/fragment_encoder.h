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
#include "signcom/core/skeleton.h"

namespace signcom::packer {

struct FragmentSource {
  std::uint32_t frame_count = 0;
  std::uint16_t joint_count = 0;
  std::uint16_t translated_count = 0;
  std::uint16_t marker_count = 0;
  std::span<const glm::quat> rotations;        // [f * joint_count + j]
  std::span<const glm::vec3> translations;     // [f * translated_count + k]
  std::span<const glm::vec3> markers;          // [f * marker_count + m]
  std::span<const std::uint8_t> marker_valid;  // empty: all valid
  // Per joint of the part, in (0, 1]: the joint's rotations are quantised with
  // rotation_scale(rotation_bits) x precision steps per unit (at least kMinRotationScale). Empty:
  // all 1. rotation_precision_from_skeleton gives values that make every joint contribute alike
  // to the model-space error.
  std::span<const float> rotation_precision;
};

struct CodecOptions {
  int rotation_bits = 15;  // quantisation of rotation components (scale of the most precise joint)
  // Translations are quantised over the fragment's range with 2^position_bits - 1 levels; face
  // markers use it as the most levels their range may take (see marker_step).
  int position_bits = 16;
  // Face markers: the absolute quantisation step, in the markers' unit (millimetres for C3D), on a
  // grid of multiples of the step. The rule: an optical marker is good to a few tenths of a
  // millimetre, so a marker may move by at most 0.1 mm in 3-D, and a per-axis step s rounds each
  // axis by s / 2, i.e. the point by s * sqrt(3) / 2: s = 0.1 mm bounds it at 0.087 mm. Where a
  // fragment's range would need more than 2^position_bits - 1 steps the step grows to fit it. 0:
  // the markers are quantised like translations.
  float marker_step = 0.1f;
  // Draco codes a section's symbols either "tagged" (one entropy-coded bit length per point, then
  // the values' bits as they are) or "raw" (every value entropy-coded). false: always tagged, which
  // decodes about 1.5x faster; true: the smaller of the two per section (take01's motion about 9%
  // smaller, the sample corpus's face markers 6%). Both are Draco point clouds the decoder reads
  // alike.
  bool smallest_symbols = false;
};

// Encodes one fragment. Errors: mismatch (spans shorter than the counts say), bad_value (bits out
// of [4, 16], no frames, a non-finite position), decode (Draco refused to encode).
Result<std::vector<std::byte>> encode_fragment(const FragmentSource& source, const CodecOptions& options);

// Smallest per-joint rotation scale the encoder uses (about 7 bits).
inline constexpr int kMinRotationScale = 63;

// Per-joint rotation precision for `skeleton` (indexed like its joints): a rotation error of a
// joint moves the points below it by at most the angle times the joint's lever, the longest
// bone path from the joint to a descendant joint or end site. precision = lever / largest lever,
// so that each joint contributes alike to the model-space error. Joints with no descendant get
// the lever of one centimetre-scale bone (0.01 of the largest lever).
std::vector<float> rotation_precision_from_skeleton(const Skeleton& skeleton);

}  // namespace signcom::packer
