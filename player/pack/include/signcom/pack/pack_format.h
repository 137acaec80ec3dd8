#pragma once
// The .scpk layout constants shared by the reader (signcom::pack) and the writer (signcom::packer).
// docs/pack-format.md describes every byte; the numbers here are the single source of truth.
// All integers and floats are little-endian; load/store helpers below work on any host.

#include <array>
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

// A field of a fixed-size record: `count` little-endian values of type T, back to back from byte
// `at` of the record. T is an integer, a float, char (bytes compared as given) or StringRef.
template <class T, std::size_t N = 1>
struct Field {
  using value_type = T;
  static constexpr std::size_t count = N;
  static constexpr std::size_t width = sizeof(T) * N;
  std::size_t at = 0;
  constexpr std::size_t end() const { return at + width; }
  // The byte of element `i` (< count) within the record.
  constexpr std::size_t element(std::size_t i) const { return at + i * sizeof(T); }
};

// A string: `length` bytes from byte `offset` of the strings section (8 bytes, StringRefLayout).
struct StringRef {
  std::uint32_t offset = 0;
  std::uint32_t length = 0;
};
static_assert(sizeof(StringRef) == 8);

// A field's name and extent, for checking that a record's fields tile it.
struct FieldExtent {
  std::string_view name;
  std::size_t at = 0;
  std::size_t width = 0;
};

template <class T, std::size_t N>
constexpr FieldExtent extent(std::string_view name, Field<T, N> f) {
  return {name, f.at, f.width};
}

// True when `fields`, in order, cover [0, size) exactly: the first at 0, each next one where the
// previous ends, the last ending at `size`.
constexpr bool tiles(std::span<const FieldExtent> fields, std::size_t size) {
  std::size_t next = 0;
  for (const FieldExtent& f : fields) {
    if (f.at != next || f.width == 0) return false;
    next = f.at + f.width;
  }
  return next == size;
}

// The record layouts of docs/pack-format.md, one struct per record kind: kSize bytes, each field's
// offset and width, and kFields listing them in order (checked below to tile the record). The
// reader and the writer address every field of a record through these, never by a number.

// A StringRef as stored.
struct StringRefLayout {
  static constexpr std::size_t kSize = 8;
  static constexpr Field<std::uint32_t> offset{0};  // from the start of the strings section
  static constexpr Field<std::uint32_t> length{4};  // bytes of UTF-8, no terminator
  static constexpr FieldExtent kFields[] = {extent("offset", offset), extent("length", length)};
};

// The fixed part of the header (bytes 0-47); the section directory follows it.
struct HeaderLayout {
  static constexpr std::size_t kSize = 48;
  static constexpr Field<char, 4> magic{0};  // "SCPK"
  static constexpr Field<std::uint32_t> version{4};
  static constexpr Field<std::uint32_t> page_size{8};
  static constexpr Field<std::uint32_t> flags{12};  // 0 in versions 1 and 2
  static constexpr Field<std::uint64_t> file_size{16};
  static constexpr Field<std::uint32_t> section_count{24};
  static constexpr Field<std::uint32_t> reserved0{28};  // 0
  static constexpr Field<std::uint64_t> checksum{32};   // XXH3-64 of the header with this field zero
  static constexpr Field<std::uint64_t> reserved1{40};  // 0
  static constexpr FieldExtent kFields[] = {
      extent("magic", magic),         extent("version", version),     extent("page_size", page_size),
      extent("flags", flags),         extent("file_size", file_size), extent("section_count", section_count),
      extent("reserved0", reserved0), extent("checksum", checksum),   extent("reserved1", reserved1)};
};

// One entry of the section directory.
struct DirectoryEntryLayout {
  static constexpr std::size_t kSize = 32;
  static constexpr Field<std::uint32_t> id{0};        // SectionId
  static constexpr Field<std::uint32_t> reserved{4};  // 0
  static constexpr Field<std::uint64_t> offset{8};    // from the start of the file
  static constexpr Field<std::uint64_t> size{16};
  static constexpr Field<std::uint64_t> checksum{24};  // XXH3-64 of the section's bytes
  static constexpr FieldExtent kFields[] = {extent("id", id), extent("reserved", reserved),
                                            extent("offset", offset), extent("size", size),
                                            extent("checksum", checksum)};
};

// The skeleton section's header; joint records, then end-site records follow it.
struct SkeletonHeaderLayout {
  static constexpr std::size_t kSize = 16;
  static constexpr Field<std::uint32_t> joint_count{0};
  static constexpr Field<std::uint32_t> end_site_count{4};
  static constexpr Field<StringRef> unit{8};  // length unit of offsets and translations
  static constexpr FieldExtent kFields[] = {extent("joint_count", joint_count),
                                            extent("end_site_count", end_site_count), extent("unit", unit)};
};

struct JointRecordLayout {
  static constexpr std::size_t kSize = 24;
  static constexpr Field<StringRef> name{0};
  static constexpr Field<std::int16_t> parent{8};  // -1 for joint 0, else a smaller joint index
  static constexpr Field<std::uint8_t> part{10};   // BodyPart, a leaf part with joints
  static constexpr Field<std::uint8_t> flags{11};  // kJointAnimatedTranslation or 0
  static constexpr Field<float, 3> bind_offset{12};
  static constexpr FieldExtent kFields[] = {extent("name", name), extent("parent", parent),
                                            extent("part", part), extent("flags", flags),
                                            extent("bind_offset", bind_offset)};
};

struct EndSiteRecordLayout {
  static constexpr std::size_t kSize = 16;
  static constexpr Field<std::int16_t> parent{0};
  static constexpr Field<std::uint16_t> reserved{2};  // 0
  static constexpr Field<float, 3> offset{4};
  static constexpr FieldExtent kFields[] = {extent("parent", parent), extent("reserved", reserved),
                                            extent("offset", offset)};
};

// The sequences section's header; sequence records, marker-label refs, fragment records and (in
// version 2) block records follow it (SequencesLayout).
struct SequencesHeaderLayout {
  static constexpr std::size_t kSize = 16;
  static constexpr Field<std::uint32_t> sequence_count{0};
  static constexpr Field<std::uint32_t> fragment_frames{4};
  static constexpr Field<std::uint32_t> fragment_count{8};
  static constexpr Field<std::uint32_t> marker_label_count{12};
  static constexpr FieldExtent kFields[] = {
      extent("sequence_count", sequence_count), extent("fragment_frames", fragment_frames),
      extent("fragment_count", fragment_count), extent("marker_label_count", marker_label_count)};
};

struct SequenceRecordLayout {
  static constexpr std::size_t kSize = 64;
  static constexpr Field<StringRef> name{0};
  static constexpr Field<std::uint32_t> frame_count{8};
  static constexpr Field<std::uint32_t> marker_count{12};
  static constexpr Field<double> rate{16};                       // frames per second
  static constexpr Field<std::uint32_t> marker_label_first{24};  // index into the marker-label refs
  static constexpr Field<std::uint32_t> block_count{28};         // fragments per part
  static constexpr Field<std::uint32_t, 8> part_first{32};       // per BodyPart, or kNoFragment
  static constexpr FieldExtent kFields[] = {extent("name", name),
                                            extent("frame_count", frame_count),
                                            extent("marker_count", marker_count),
                                            extent("rate", rate),
                                            extent("marker_label_first", marker_label_first),
                                            extent("block_count", block_count),
                                            extent("part_first", part_first)};
};

// The same record in versions 1 and 2; only where `offset` may point differs (version 1: a page
// boundary; version 2: a kPayloadAlignment boundary inside the block's extent).
struct FragmentRecordLayout {
  static constexpr std::size_t kSize = 32;
  static constexpr Field<std::uint64_t> offset{0};  // absolute
  static constexpr Field<std::uint32_t> size{8};    // payload bytes, > 0
  static constexpr Field<std::uint32_t> first_frame{12};
  static constexpr Field<std::uint32_t> frame_count{16};
  static constexpr Field<std::uint8_t> part{20};         // BodyPart
  static constexpr Field<std::uint8_t, 3> reserved{21};  // 0
  static constexpr Field<std::uint64_t> checksum{24};    // XXH3-64 of the payload
  static constexpr FieldExtent kFields[] = {
      extent("offset", offset),           extent("size", size), extent("first_frame", first_frame),
      extent("frame_count", frame_count), extent("part", part), extent("reserved", reserved),
      extent("checksum", checksum)};
};

// Version 2: after the fragment records, one block record per (sequence, block), in that order.
struct BlockRecordLayout {
  static constexpr std::size_t kSize = 16;
  static constexpr Field<std::uint64_t> offset{0};     // absolute offset of the block's extent
  static constexpr Field<std::uint32_t> size{8};       // extent bytes, > 0: first payload to last's end
  static constexpr Field<std::uint32_t> reserved{12};  // 0
  static constexpr FieldExtent kFields[] = {extent("offset", offset), extent("size", size),
                                            extent("reserved", reserved)};
};

// A record layout: its fields tile it, in order.
template <class Layout>
constexpr bool layout_tiles() {
  return tiles(Layout::kFields, Layout::kSize);
}
static_assert(layout_tiles<StringRefLayout>());
static_assert(layout_tiles<HeaderLayout>());
static_assert(layout_tiles<DirectoryEntryLayout>());
static_assert(layout_tiles<SkeletonHeaderLayout>());
static_assert(layout_tiles<JointRecordLayout>());
static_assert(layout_tiles<EndSiteRecordLayout>());
static_assert(layout_tiles<SequencesHeaderLayout>());
static_assert(layout_tiles<SequenceRecordLayout>());
static_assert(layout_tiles<FragmentRecordLayout>());
static_assert(layout_tiles<BlockRecordLayout>());
// The record sizes docs/pack-format.md states.
static_assert(StringRefLayout::kSize == 8 && HeaderLayout::kSize == 48 && DirectoryEntryLayout::kSize == 32);
static_assert(SkeletonHeaderLayout::kSize == 16 && JointRecordLayout::kSize == 24 &&
              EndSiteRecordLayout::kSize == 16);
static_assert(SequencesHeaderLayout::kSize == 16 && SequenceRecordLayout::kSize == 64 &&
              FragmentRecordLayout::kSize == 32 && BlockRecordLayout::kSize == 16);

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
inline constexpr SectionId kSectionOrder[kSectionCount] = {SectionId::strings, SectionId::skeleton,
                                                           SectionId::index,   SectionId::sequences,
                                                           SectionId::face,    SectionId::fragments};
// Position of a section in the directory and in the order of the file.
constexpr std::size_t section_index(SectionId id) {
  return static_cast<std::size_t>(id) - 1;
}
// The byte of the file where section `id`'s directory entry starts.
constexpr std::size_t directory_entry_at(SectionId id) {
  return HeaderLayout::kSize + section_index(id) * DirectoryEntryLayout::kSize;
}

// One value per section, addressed by SectionId.
template <class T>
struct PerSection {
  std::array<T, kSectionCount> values{};
  constexpr T& operator[](SectionId id) { return values[section_index(id)]; }
  constexpr const T& operator[](SectionId id) const { return values[section_index(id)]; }
};

inline constexpr std::size_t kHeaderFixedSize = HeaderLayout::kSize;
inline constexpr std::size_t kDirectoryEntrySize = DirectoryEntryLayout::kSize;
inline constexpr std::size_t kHeaderSize = kHeaderFixedSize + kSectionCount * kDirectoryEntrySize;
static_assert(kHeaderSize == 240);
// Metadata sections start on 8-byte boundaries; the fragments section on a page boundary in
// version 1 and on a kPayloadAlignment boundary in version 2.
inline constexpr std::size_t kSectionAlignment = 8;
// Version 2: every payload starts on this boundary (the first of a block at its extent's start).
inline constexpr std::size_t kPayloadAlignment = 16;

constexpr std::uint64_t align_up(std::uint64_t v, std::uint64_t a) {
  return (v + a - 1) / a * a;
}

// Where section `id` starts when the section before it ends at `previous_end` (kHeaderSize for the
// strings section), in a pack of format `version`: the one offset the writer writes and the reader
// accepts.
constexpr std::uint64_t section_start(SectionId id, std::uint64_t previous_end, std::uint32_t version) {
  if (id != SectionId::fragments) return align_up(previous_end, kSectionAlignment);
  return align_up(previous_end, version == kVersion1 ? kPageSize : kPayloadAlignment);
}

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

// Where the records of the skeleton section lie, from its counts.
struct SkeletonLayout {
  std::uint64_t joint_count = 0;
  std::uint64_t end_site_count = 0;
  constexpr std::uint64_t joint_at(std::uint64_t j) const {
    return SkeletonHeaderLayout::kSize + j * JointRecordLayout::kSize;
  }
  constexpr std::uint64_t end_site_at(std::uint64_t e) const {
    return joint_at(joint_count) + e * EndSiteRecordLayout::kSize;
  }
  // The exact size of the section.
  constexpr std::uint64_t size() const { return end_site_at(end_site_count); }
};

// Where the tables of the sequences section lie, from its counts (block_count 0 in version 1).
struct SequencesLayout {
  std::uint64_t sequence_count = 0;
  std::uint64_t marker_label_count = 0;
  std::uint64_t fragment_count = 0;
  std::uint64_t block_count = 0;
  constexpr std::uint64_t sequence_at(std::uint64_t i) const {
    return SequencesHeaderLayout::kSize + i * SequenceRecordLayout::kSize;
  }
  constexpr std::uint64_t label_at(std::uint64_t i) const {
    return sequence_at(sequence_count) + i * StringRefLayout::kSize;
  }
  constexpr std::uint64_t fragment_at(std::uint64_t i) const {
    return label_at(marker_label_count) + i * FragmentRecordLayout::kSize;
  }
  constexpr std::uint64_t block_at(std::uint64_t i) const {
    return fragment_at(fragment_count) + i * BlockRecordLayout::kSize;
  }
  // The exact size of the section.
  constexpr std::uint64_t size() const { return block_at(block_count); }
};

// A string is a (u32 offset, u32 length) reference into the strings section.
inline constexpr std::size_t kStringRefSize = StringRefLayout::kSize;

// Skeleton section: header, joint records, end-site records.
inline constexpr std::size_t kSkeletonHeaderSize = SkeletonHeaderLayout::kSize;
inline constexpr std::size_t kJointRecordSize = JointRecordLayout::kSize;
inline constexpr std::size_t kEndSiteRecordSize = EndSiteRecordLayout::kSize;
inline constexpr std::uint8_t kJointAnimatedTranslation = 1;
inline constexpr std::uint32_t kMaxJoints = 65535;

// Sequences section: header, sequence records, marker-label refs, fragment records, block records.
inline constexpr std::size_t kSequencesHeaderSize = SequencesHeaderLayout::kSize;
inline constexpr std::size_t kSequenceRecordSize = SequenceRecordLayout::kSize;
inline constexpr std::uint32_t kNoFragment = 0xFFFFFFFFu;
// Limits that keep a fragment's decoded size bounded (readers size buffers from the tables):
// fragment_frames at most kMaxFragmentFrames, and frames x joints of a part (or frames x markers)
// of one fragment at most kMaxFragmentSamples.
inline constexpr std::uint32_t kMaxFragmentFrames = 65536;
inline constexpr std::uint64_t kMaxFragmentSamples = std::uint64_t{1} << 22;
inline constexpr std::uint32_t kMaxMarkers = 65535;

inline constexpr std::size_t kFragmentRecordSize = FragmentRecordLayout::kSize;
inline constexpr std::size_t kBlockRecordSize = BlockRecordLayout::kSize;

// The field offsets of the layouts above as plain numbers, for code that stores a field by offset.
namespace header {
inline constexpr std::size_t kMagicAt = HeaderLayout::magic.at;
inline constexpr std::size_t kVersionAt = HeaderLayout::version.at;
inline constexpr std::size_t kPageSizeAt = HeaderLayout::page_size.at;
inline constexpr std::size_t kFlagsAt = HeaderLayout::flags.at;
inline constexpr std::size_t kFileSizeAt = HeaderLayout::file_size.at;
inline constexpr std::size_t kSectionCountAt = HeaderLayout::section_count.at;
inline constexpr std::size_t kReserved0At = HeaderLayout::reserved0.at;
inline constexpr std::size_t kHeaderChecksumAt = HeaderLayout::checksum.at;
inline constexpr std::size_t kReserved1At = HeaderLayout::reserved1.at;
}  // namespace header
namespace dir {
inline constexpr std::size_t kIdAt = DirectoryEntryLayout::id.at;
inline constexpr std::size_t kReservedAt = DirectoryEntryLayout::reserved.at;
inline constexpr std::size_t kOffsetAt = DirectoryEntryLayout::offset.at;
inline constexpr std::size_t kSizeAt = DirectoryEntryLayout::size.at;
inline constexpr std::size_t kChecksumAt = DirectoryEntryLayout::checksum.at;
}  // namespace dir
namespace seq {
inline constexpr std::size_t kNameAt = SequenceRecordLayout::name.at;
inline constexpr std::size_t kFrameCountAt = SequenceRecordLayout::frame_count.at;
inline constexpr std::size_t kMarkerCountAt = SequenceRecordLayout::marker_count.at;
inline constexpr std::size_t kRateAt = SequenceRecordLayout::rate.at;
inline constexpr std::size_t kMarkerLabelFirstAt = SequenceRecordLayout::marker_label_first.at;
inline constexpr std::size_t kBlockCountAt = SequenceRecordLayout::block_count.at;
inline constexpr std::size_t kPartFirstAt = SequenceRecordLayout::part_first.at;
}  // namespace seq
namespace frag {
inline constexpr std::size_t kOffsetAt = FragmentRecordLayout::offset.at;
inline constexpr std::size_t kSizeAt = FragmentRecordLayout::size.at;
inline constexpr std::size_t kFirstFrameAt = FragmentRecordLayout::first_frame.at;
inline constexpr std::size_t kFrameCountAt = FragmentRecordLayout::frame_count.at;
inline constexpr std::size_t kPartAt = FragmentRecordLayout::part.at;
inline constexpr std::size_t kReservedAt = FragmentRecordLayout::reserved.at;
inline constexpr std::size_t kChecksumAt = FragmentRecordLayout::checksum.at;
}  // namespace frag
namespace block {
inline constexpr std::size_t kOffsetAt = BlockRecordLayout::offset.at;
inline constexpr std::size_t kSizeAt = BlockRecordLayout::size.at;
inline constexpr std::size_t kReservedAt = BlockRecordLayout::reserved.at;
}  // namespace block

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

// The StringRef stored at byte `at` of `bytes` (the caller has checked the bounds), and its store.
inline StringRef load_ref(std::span<const std::byte> bytes, std::size_t at) {
  return {load<std::uint32_t>(bytes, at + StringRefLayout::offset.at),
          load<std::uint32_t>(bytes, at + StringRefLayout::length.at)};
}
inline void store_ref(std::span<std::byte> bytes, std::size_t at, StringRef ref) {
  store(bytes, at + StringRefLayout::offset.at, ref.offset);
  store(bytes, at + StringRefLayout::length.at, ref.length);
}

// Field `f` (element `i` of an array field) of the record that starts at byte `record` of
// `bytes`. The caller has checked that the record lies inside `bytes`.
template <class T, std::size_t N>
T get(std::span<const std::byte> bytes, std::size_t record, Field<T, N> f, std::size_t i = 0) {
  if constexpr (std::is_same_v<T, StringRef>)
    return load_ref(bytes, record + f.element(i));
  else
    return load<T>(bytes, record + f.element(i));
}

// Stores `v` as field `f` (element `i` of an array field) of the record at byte `record`.
template <class T, std::size_t N>
void put(std::span<std::byte> bytes, std::size_t record, Field<T, N> f, std::type_identity_t<T> v,
         std::size_t i = 0) {
  if constexpr (std::is_same_v<T, StringRef>)
    store_ref(bytes, record + f.element(i), v);
  else
    store(bytes, record + f.element(i), v);
}

}  // namespace signcom::pack::format
