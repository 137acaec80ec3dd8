#pragma once
// What tests/data/pack/golden-v1.scpk and golden-v2.scpk hold (the same content in format versions
// 1 and 2). tests/unit/packer/make_golden_pack.cpp wrote them from these definitions;
// test_pack_reader checks the committed files still read back to them.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace signcom::test::golden {

inline constexpr std::uint32_t kFragmentFrames = 8;
// Sequence 0: "take01", 10 frames at 100 Hz, 3 face markers (two fragments per part, the second
// partial). Sequence 1: "take02", 6 frames at 120 Hz, no face.
inline constexpr std::string_view kSeq0Name = "take01";
inline constexpr std::uint32_t kSeq0Frames = 10;
inline constexpr double kSeq0FrameTime = 0.01;
inline constexpr std::size_t kSeq0Markers = 3;
inline constexpr std::string_view kSeq1Name = "take02";
inline constexpr std::uint32_t kSeq1Frames = 6;
inline constexpr double kSeq1FrameTime = 1.0 / 120.0;
inline constexpr std::string_view kUnit = "cm";
// Codec options used: rotation_bits 15, position_bits 16.
inline constexpr int kRotationBits = 15;
inline constexpr int kPositionBits = 16;
// golden-v2.scpk's face markers: codec version 3's absolute grid step (CodecOptions::marker_step).
inline constexpr float kMarkerStep = 0.1f;

// The opaque index and face blobs.
inline std::vector<std::byte> index_blob() {
  std::vector<std::byte> b;
  for (char c : std::string_view("IDX-golden")) b.push_back(static_cast<std::byte>(c));
  for (int i = 0; i < 22; ++i) b.push_back(static_cast<std::byte>(i * 11));
  return b;
}
inline std::vector<std::byte> face_blob() {
  std::vector<std::byte> b;
  for (char c : std::string_view("FACE")) b.push_back(static_cast<std::byte>(c));
  for (int i = 0; i < 9; ++i) b.push_back(static_cast<std::byte>(255 - i));
  return b;
}

}  // namespace signcom::test::golden
