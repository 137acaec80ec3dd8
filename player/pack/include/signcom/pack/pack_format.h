#pragma once
// The .scpk layout constants shared by the reader (signcom::pack) and the writer (signcom::packer).
// docs/pack-format.md describes every byte; the numbers here are the single source of truth.
// All integers and floats are little-endian; load/store helpers below work on any host.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <type_traits>

namespace signcom::pack::format {

inline constexpr char kMagic[4] = {'S', 'C', 'P', 'K'};
// Version 2 lays the fragments out block by block (the parts of one block back to back in one
// page-fitted extent, listed in a block table); version 1 gave every fragment its own page. Both
// share the header, the directory and every metadata record; readers read both.
inline constexpr std::uint32_t kVersion1 = 1;
inline constexpr std::uint32_t kVersion2 = 2;
inline constexpr std::uint32_t kVersion = kVersion2;  // what writers write by default
inline constexpr std::uint32_t kPageSize = 4096;

// Header: a fixed part, then the section directory.
inline constexpr std::size_t kHeaderFixedSize = 48;
inline constexpr std::size_t kDirectoryEntrySize = 32;
namespace header {
inline constexpr std::size_t kMagicAt = 0;            // char[4] "SCPK"
inline constexpr std::size_t kVersionAt = 4;          // u32
inline constexpr std::size_t kPageSizeAt = 8;         // u32
inline constexpr std::size_t kFlagsAt = 12;           // u32, 0 in version 1
inline constexpr std::size_t kFileSizeAt = 16;        // u64
inline constexpr std::size_t kSectionCountAt = 24;    // u32
inline constexpr std::size_t kReserved0At = 28;       // u32, 0
inline constexpr std::size_t kHeaderChecksumAt = 32;  // u64, XXH3-64 of the header with this field zero
inline constexpr std::size_t kReserved1At = 40;       // u64, 0
}  // namespace header
namespace dir {
inline constexpr std::size_t kIdAt = 0;         // u32 SectionId
inline constexpr std::size_t kReservedAt = 4;   // u32, 0
inline constexpr std::size_t kOffsetAt = 8;     // u64, from the start of the file
inline constexpr std::size_t kSizeAt = 16;      // u64
inline constexpr std::size_t kChecksumAt = 24;  // u64, XXH3-64 of the section's bytes
}  // namespace dir

// Sections, stored in this order, each exactly once.
enum class SectionId : std::uint32_t {
  strings = 1,
  skeleton = 2,
  index = 3,
  sequences = 4,
  face = 5,
  fragments = 6,
};
inline constexpr std::uint32_t kSectionCount = 6;
// Position of a section in the directory and in the order of the file.
constexpr std::size_t section_index(SectionId id) {
  return static_cast<std::size_t>(id) - 1;
}
inline constexpr std::size_t kHeaderSize = kHeaderFixedSize + kSectionCount * kDirectoryEntrySize;
// Metadata sections start on 8-byte boundaries; the fragments section on a page boundary in
// version 1 and on a kPayloadAlignment boundary in version 2.
inline constexpr std::size_t kSectionAlignment = 8;

constexpr std::string_view section_name(SectionId id) {
  switch (id) {
    case SectionId::strings:
      return "strings";
    case SectionId::skeleton:
      return "skeleton";
    case SectionId::index:
      return "index";
    case SectionId::sequences:
      return "sequences";
    case SectionId::face:
      return "face";
    case SectionId::fragments:
      return "fragments";
  }
  return "unknown";
}

// A string is a (u32 offset, u32 length) reference into the strings section.
inline constexpr std::size_t kStringRefSize = 8;

// Skeleton section: header, joint records, end-site records.
inline constexpr std::size_t kSkeletonHeaderSize = 16;  // u32 joints, u32 end sites, StringRef unit
inline constexpr std::size_t kJointRecordSize = 24;     // StringRef name, i16 parent, u8 part, u8 flags,
                                                        // f32[3] bind offset
inline constexpr std::size_t kEndSiteRecordSize = 16;   // i16 parent, u16 0, f32[3] offset
inline constexpr std::uint8_t kJointAnimatedTranslation = 1;
inline constexpr std::uint32_t kMaxJoints = 65535;

// Sequences section: header, sequence records, marker-label refs, fragment records.
inline constexpr std::size_t kSequencesHeaderSize = 16;  // u32 sequences, u32 fragment_frames,
                                                         // u32 fragments, u32 marker labels
inline constexpr std::size_t kSequenceRecordSize = 64;
namespace seq {
inline constexpr std::size_t kNameAt = 0;               // StringRef
inline constexpr std::size_t kFrameCountAt = 8;         // u32
inline constexpr std::size_t kMarkerCountAt = 12;       // u32
inline constexpr std::size_t kRateAt = 16;              // f64 frames per second
inline constexpr std::size_t kMarkerLabelFirstAt = 24;  // u32 index into the marker-label refs
inline constexpr std::size_t kBlockCountAt = 28;        // u32 fragments per part
inline constexpr std::size_t kPartFirstAt = 32;         // u32[8] first fragment per BodyPart, or kNoFragment
}  // namespace seq
inline constexpr std::uint32_t kNoFragment = 0xFFFFFFFFu;
// Limits that keep a fragment's decoded size bounded (readers size buffers from the tables):
// fragment_frames at most kMaxFragmentFrames, and frames x joints of a part (or frames x markers)
// of one fragment at most kMaxFragmentSamples.
inline constexpr std::uint32_t kMaxFragmentFrames = 65536;
inline constexpr std::uint64_t kMaxFragmentSamples = std::uint64_t{1} << 22;
inline constexpr std::uint32_t kMaxMarkers = 65535;

inline constexpr std::size_t kFragmentRecordSize = 32;
namespace frag {
inline constexpr std::size_t kOffsetAt = 0;       // u64 absolute; v1 page-aligned, v2 16-byte aligned
inline constexpr std::size_t kSizeAt = 8;         // u32 payload bytes, > 0
inline constexpr std::size_t kFirstFrameAt = 12;  // u32
inline constexpr std::size_t kFrameCountAt = 16;  // u32
inline constexpr std::size_t kPartAt = 20;        // u8 BodyPart
inline constexpr std::size_t kReservedAt = 21;    // u8[3], 0
inline constexpr std::size_t kChecksumAt = 24;    // u64 XXH3-64 of the payload
}  // namespace frag

// Version 2: after the fragment records, one block record per (sequence, block), in that order.
inline constexpr std::size_t kBlockRecordSize = 16;
namespace block {
inline constexpr std::size_t kOffsetAt = 0;    // u64 absolute offset of the block's extent
inline constexpr std::size_t kSizeAt = 8;      // u32 extent bytes, > 0: first payload to last payload's end
inline constexpr std::size_t kReservedAt = 12;  // u32, 0
}  // namespace block
// Version 2: every payload starts on this boundary (the first of a block at its extent's start).
inline constexpr std::size_t kPayloadAlignment = 16;

constexpr std::uint64_t align_up(std::uint64_t v, std::uint64_t a) {
  return (v + a - 1) / a * a;
}

// Pages of `page` bytes that [offset, offset + size) touches (size > 0).
constexpr std::uint64_t pages_touched(std::uint64_t offset, std::uint64_t size, std::uint64_t page) {
  return (offset + size - 1) / page - offset / page + 1;
}

// Version 2: the most zero bytes written before an extent to keep it off a page boundary.
inline constexpr std::uint64_t kMaxExtentPadding = kPageSize / 4;

// Version 2's placement of a block extent of `size` bytes after bytes ending at `end`: the next
// payload boundary, unless the extent would then touch one page more than its size needs and the
// next page boundary is at most kMaxExtentPadding bytes away; then that page boundary. Zeros stay
// under a quarter page per block, and a block is read with the fewest pages its size allows or
// one more (a page it shares with the block before, which sequential playback has just read).
constexpr std::uint64_t place_extent(std::uint64_t end, std::uint64_t size, std::uint64_t page) {
  const std::uint64_t packed = align_up(end, kPayloadAlignment);
  if (size == 0 || pages_touched(packed, size, page) == align_up(size, page) / page) return packed;
  const std::uint64_t paged = align_up(end, page);
  return paged - end <= kMaxExtentPadding ? paged : packed;
}

// Little-endian loads and stores at a byte offset. The caller has checked the bounds.
template <class T>
T load(std::span<const std::byte> bytes, std::size_t at) {
  T v;
  std::memcpy(&v, bytes.data() + at, sizeof(T));
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
    if constexpr (std::is_floating_point_v<T>) {
      using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
      v = std::bit_cast<T>(std::byteswap(std::bit_cast<U>(v)));
    } else {
      v = std::byteswap(v);
    }
  }
  return v;
}

template <class T>
void store(std::span<std::byte> bytes, std::size_t at, T v) {
  // A store outside `bytes` is a programming error of the writer: it is dropped, never made.
  if (bytes.data() == nullptr || at > bytes.size() || bytes.size() - at < sizeof(T)) return;
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
    if constexpr (std::is_floating_point_v<T>) {
      using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
      v = std::bit_cast<T>(std::byteswap(std::bit_cast<U>(v)));
    } else {
      v = std::byteswap(v);
    }
  }
  std::memcpy(bytes.data() + at, &v, sizeof(T));
}

}  // namespace signcom::pack::format
