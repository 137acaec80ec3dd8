#pragma once
// Layout of the index blob (docs/index-format.md), shared by the builder and the parser.
// All integers little-endian.

#include <cstddef>
#include <cstdint>
#include <span>

namespace signcom::index::format {

inline constexpr std::size_t kHeaderSize = 32;
inline constexpr std::size_t kGlossRecordSize = 16;   // name offset, name length, first motion, count
inline constexpr std::size_t kTierRecordSize = 8;     // name offset, name length
inline constexpr std::size_t kMotionRecordSize = 24;  // sequence, in, out, parts, tier, first field, count
inline constexpr std::size_t kFieldRecordSize = 16;   // key offset, key length, value offset, length

// Header field offsets.
inline constexpr std::size_t kOffMagic = 0;
inline constexpr std::size_t kOffVersion = 4;
inline constexpr std::size_t kOffFlags = 6;
inline constexpr std::size_t kOffGlossCount = 8;
inline constexpr std::size_t kOffMotionCount = 12;
inline constexpr std::size_t kOffTierCount = 16;
inline constexpr std::size_t kOffFieldCount = 20;
inline constexpr std::size_t kOffStringBytes = 24;
inline constexpr std::size_t kOffTotalSize = 28;

// Readers: the caller has checked that [at, at + N) lies inside `b`.
inline std::uint16_t read_u16(std::span<const std::byte> b, std::size_t at) {
  return static_cast<std::uint16_t>(std::to_integer<unsigned>(b[at]) |
                                    (std::to_integer<unsigned>(b[at + 1]) << 8u));
}
inline std::uint32_t read_u32(std::span<const std::byte> b, std::size_t at) {
  return std::to_integer<std::uint32_t>(b[at]) | (std::to_integer<std::uint32_t>(b[at + 1]) << 8u) |
         (std::to_integer<std::uint32_t>(b[at + 2]) << 16u) |
         (std::to_integer<std::uint32_t>(b[at + 3]) << 24u);
}

// Writers: the caller has sized `b`.
inline void write_u16(std::span<std::byte> b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::byte>(v & 0xffu);
  b[at + 1] = static_cast<std::byte>(v >> 8u);
}
inline void write_u32(std::span<std::byte> b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::byte>((v >> (8u * i)) & 0xffu);
}

}  // namespace signcom::index::format
