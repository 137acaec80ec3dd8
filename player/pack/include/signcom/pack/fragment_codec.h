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
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/error.h"

namespace signcom::pack {

// Caller-owned output buffers for one decoded fragment. The counts state what the caller expects
// (from the pack's skeleton and sequence tables); decode_fragment refuses a payload that disagrees.
struct FragmentView {
  std::uint32_t frame_count = 0;
  std::uint16_t joint_count = 0;         // joints of the part (0 for Face)
  std::uint16_t translated_count = 0;    // joints of the part with animated translation (the root)
  std::uint16_t marker_count = 0;        // Face part only
  std::span<glm::quat> rotations;        // frame-major: [f * joint_count + j]
  std::span<glm::vec3> translations;     // [f * translated_count + k]
  std::span<glm::vec3> markers;          // [f * marker_count + m]
  std::span<std::uint8_t> marker_valid;  // [f * marker_count + m], 1 = valid
};

// Owned storage for decoding one fragment at a time outside the player's pool (tools, tests).
// fit(shape) sizes the buffers for `shape` (PackReader::fragment_shape) and returns it with its
// spans pointing at them; the capacity is kept across calls. The spans stay valid until the next
// fit() or the object's end.
struct FragmentBuffers {
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<glm::vec3> markers;
  std::vector<std::uint8_t> marker_valid;

  FragmentView fit(FragmentView shape) {
    const std::size_t frames = shape.frame_count;
    rotations.resize(frames * shape.joint_count);
    translations.resize(frames * shape.translated_count);
    markers.resize(frames * shape.marker_count);
    marker_valid.resize(markers.size());
    shape.rotations = rotations;
    shape.translations = translations;
    shape.markers = markers;
    shape.marker_valid = marker_valid;
    return shape;
  }
};

// Decodes `payload` into `out`. On success every span entry for the frame_count frames is written;
// rotations are unit quaternions. On failure the contents of `out` are unspecified. Errors:
// truncated (payload shorter than its header announces), bad_magic, bad_version, mismatch (counts
// differ from `out`'s, or `out`'s spans are too small), bad_value (a header field out of range),
// decode (Draco refused a section or its content disagrees with the header).
Result<void> decode_fragment(std::span<const std::byte> payload, const FragmentView& out);

// Frames [first, first + count) of a fragment.
struct FrameRange {
  std::uint32_t first = 0;
  std::uint32_t count = 0;
};

// Decodes frames [range.first, range.first + range.count) of `payload` into `out`: out's counts
// state the whole fragment, as for decode_fragment (frame_count is the fragment's), and its spans
// hold range.count frames, frame range.first + i in row i. The values are bit for bit those
// decode_fragment gives for the same frames. The work stops at the range's last frame (prediction
// runs from frame 0, quaternions are rebuilt and positions placed for the range only), except that
// every entropy-coded symbol of the payload is still read: the same header, table, section and
// symbol-stream checks apply as for decode_fragment, and the same errors; in addition mismatch when
// the range is empty or not inside the fragment. Residuals past the range's last frame are not
// integrated, so their range check (decode: "residuals leave the quantisation range") applies to
// the frames up to the range's last only. Allocates nothing after warm-up (per-thread scratch).
Result<void> decode_fragment_frames(std::span<const std::byte> payload, const FragmentView& out,
                                    FrameRange range);

// The payload layout, shared with the encoder (dbtool) and documented in docs/pack-format.md.
// All integers little-endian. A "section" is: u8 prediction order (1 or 2; 0 when empty), u32 size,
// then `size` bytes of a Draco point cloud (bitstream 2.3, sequential encoding, one GENERIC int32
// attribute of 3 or 4 components, no Draco prediction) holding prediction residuals, channel-major:
// the points of a channel are its frames 1 .. frame_count - 1 in order (frame 0 is in the table).
// Constant channels have no points; a section with no points is empty (order 0, size 0).
//   fixed header (kFixedHeaderSize bytes): magic "SCFC", u8 version, u8 rotation_bits,
//     u8 position_bits, u8 reserved 0, u32 frame_count, u16 joint_count, u16 translated_count,
//     u16 marker_count, u16 reserved 0;
//   rotations: if joint_count > 0, joint_count mode bytes, then joint_count u16 quantisation scales
//     (1 .. rotation_scale(rotation_bits)), then per joint its frame-0 quantised
//     components (3 or 4 x i16, the dropped one skipped); then two sections: the joints that drop a
//     component (3 components), the joints that keep all four;
//   translations: if translated_count > 0, a position table; then one section;
//   markers: if marker_count > 0, the validity mask, ceil(frame_count * marker_count / 8) bytes,
//     bit i (LSB first) for sample i = f * marker_count + m, 1 = valid; then a position table;
//     then one section. Invalid samples decode to values interpolated from their valid neighbours.
//   A position table: f32 origin x, y, z, f32 step, one mode byte per channel (0 or
//     kModeConstant), then per channel its frame-0 quantised x, y, z (3 x u16).
// Rotations are quantised as round(c * scale_j), scale_j <= rotation_scale(bits); positions as
// round((v - origin) / step) in [0, 2^bits - 1]. The encoder chooses the step: translations span
// the fragment's range, markers an absolute step (packer::CodecOptions::marker_step).
// Version 3 differs from version 2 in the marker section only: when it has points, its first
// channel (frame_count - 1 points, before the moving markers' channels) is a common residual that
// the decoder adds to every marker channel's residual of the same frame and component before
// integrating. Version 2 payloads (the same without the common channel) are read too.
namespace codec {
inline constexpr std::uint8_t kMagic[4] = {'S', 'C', 'F', 'C'};
inline constexpr std::uint8_t kVersion = 3;     // written by the encoder
inline constexpr std::uint8_t kMinVersion = 2;  // oldest version decode_fragment reads
inline constexpr std::size_t kFixedHeaderSize = 20;
inline constexpr int kSectionCount = 4;
inline constexpr int kMinBits = 4;
inline constexpr int kMaxBits = 16;
// Rotation mode byte: low 3 bits are the dropped component (0..3 = x, y, z, w; that component is
// rebuilt as +sqrt(1 - others^2)) or kModeAllComponents; kModeConstant marks a channel whose every
// frame equals its first.
inline constexpr std::uint8_t kModeAllComponents = 4;
inline constexpr std::uint8_t kModeComponentMask = 0x07;
inline constexpr std::uint8_t kModeConstant = 0x08;

// Quantisation scale of rotation components for `bits` (2^(bits-1) - 1).
constexpr int rotation_scale(int bits) {
  return (1 << (bits - 1)) - 1;
}
}  // namespace codec

}  // namespace signcom::pack
