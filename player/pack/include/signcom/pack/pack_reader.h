#pragma once
// Reading a .scpk pack (docs/pack-format.md): the header, the metadata sections and the fragment
// tables are checked when the pack is opened; fragment payloads are checked (bounds and XXH3
// checksum) each time they are handed out. Every offset and size is checked before use, so any
// byte sequence gives either a PackReader or an Error naming the section or fragment, never a crash.
// A fragment record whose payload location is wrong (outside the fragments section, past the end,
// misaligned, empty, overlapping or leaving a gap) does not refuse the pack: that fragment is marked
// damaged (damaged_fragments()) and every read or decode of it returns the damage as an Error.

#include <array>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/body_part.h"
#include "signcom/core/error.h"
#include "signcom/core/skeleton.h"
#include "signcom/pack/fragment_codec.h"
#include "signcom/pack/pack_format.h"

namespace signcom::pack {

// One entry of the section directory.
struct SectionInfo {
  format::SectionId id = format::SectionId::strings;
  std::uint64_t offset = 0;  // from the start of the file
  std::uint64_t size = 0;
  std::uint64_t checksum = 0;  // XXH3-64 of the section's bytes
};

// One fragment: `frame_count` frames of one body part of one sequence, one payload (version 1: on
// its own page; version 2: inside its block's extent, 16-byte aligned).
struct FragmentInfo {
  std::uint64_t offset = 0;    // absolute
  std::uint64_t checksum = 0;  // XXH3-64 of the payload
  std::uint32_t size = 0;      // payload bytes
  std::uint32_t first_frame = 0;
  std::uint32_t frame_count = 0;
  std::uint32_t sequence = 0;  // index into sequences()
  BodyPart part = BodyPart::LowerBody;
  // True when the record's offset or size cannot be trusted (see FragmentDamage): offset and size
  // are then as stored, possibly outside the file, and must not be followed.
  bool damaged = false;
};

// A random-access range of records read from the pack's tables on access: the reader keeps its
// fragment and block records in the file (mapped or given), not in memory, so that a pack of a
// million fragments costs a bit per fragment in memory. Elements are values; a view stays valid as
// long as its reader (and its bytes) do.
template <class T>
class RecordView {
 public:
  using Get = T (*)(const void* owner, std::size_t index);
  class iterator;

  RecordView() = default;
  RecordView(const void* owner, Get get, std::size_t first, std::size_t count)
      : owner_(owner), get_(get), first_(first), count_(count) {}
  T operator[](std::size_t i) const {
    assert(i < count_);
    return get_(owner_, first_ + i);
  }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  T front() const { return (*this)[0]; }
  T back() const { return (*this)[count_ - 1]; }
  iterator begin() const;
  iterator end() const;

 private:
  const void* owner_ = nullptr;
  Get get_ = nullptr;
  std::size_t first_ = 0, count_ = 0;
};

// Holds a copy of its view, so that an iterator stays valid after the view it came from is gone.
template <class T>
class RecordView<T>::iterator {
 public:
  using iterator_concept = std::random_access_iterator_tag;
  using iterator_category = std::input_iterator_tag;
  using value_type = T;
  using difference_type = std::ptrdiff_t;
  using reference = T;
  iterator() = default;
  iterator(const RecordView& v, std::size_t i) : view_(v), i_(i) {}
  T operator*() const { return view_[i_]; }
  T operator[](difference_type n) const {
    return view_[static_cast<std::size_t>(static_cast<difference_type>(i_) + n)];
  }
  iterator& operator++() {
    ++i_;
    return *this;
  }
  iterator operator++(int) {
    iterator t = *this;
    ++i_;
    return t;
  }
  iterator& operator--() {
    --i_;
    return *this;
  }
  iterator operator--(int) {
    iterator t = *this;
    --i_;
    return t;
  }
  iterator& operator+=(difference_type n) {
    i_ = static_cast<std::size_t>(static_cast<difference_type>(i_) + n);
    return *this;
  }
  iterator& operator-=(difference_type n) { return *this += -n; }
  friend iterator operator+(iterator a, difference_type n) { return a += n; }
  friend iterator operator+(difference_type n, iterator a) { return a += n; }
  friend iterator operator-(iterator a, difference_type n) { return a -= n; }
  friend difference_type operator-(const iterator& a, const iterator& b) {
    return static_cast<difference_type>(a.i_) - static_cast<difference_type>(b.i_);
  }
  friend bool operator==(const iterator& a, const iterator& b) { return a.i_ == b.i_; }
  friend auto operator<=>(const iterator& a, const iterator& b) { return a.i_ <=> b.i_; }

 private:
  RecordView view_;
  std::size_t i_ = 0;
};

template <class T>
typename RecordView<T>::iterator RecordView<T>::begin() const {
  return {*this, 0};
}
template <class T>
typename RecordView<T>::iterator RecordView<T>::end() const {
  return {*this, count_};
}

// A fragment record found unusable at open: its payload location is wrong (or, in version 2, its
// block's extent is), the rest of the pack is sound. `error.where` is the record's place ("pack section
// 'sequences' @byte N", with the file name in front when opened from a file), `error.message` names the
// fragment and says what is wrong
// ("fragment seq 1 'take02' part LeftFingers #1 points past the end (offset X + size Y > file size Z)").
struct FragmentDamage {
  std::uint32_t index = 0;      // into fragments()
  std::uint64_t record_at = 0;  // absolute byte of the 32-byte fragment record (or 16-byte block record)
  Error error;
};

// Version 2: the extent holding every part's payload of one block of one sequence, back to back,
// for reading a block in one request.
struct BlockInfo {
  std::uint64_t offset = 0;  // absolute
  std::uint32_t size = 0;    // first payload's start to the last payload's end
  std::uint32_t sequence = 0;
  std::uint32_t block = 0;  // block index within the sequence
  bool damaged = false;     // the extent cannot be trusted; its fragments are damaged too
};

struct SequenceInfo {
  std::string name;
  std::uint32_t frame_count = 0;
  double rate = 0.0;  // frames per second
  // Face markers, empty when the sequence has none. Sequences with the same labels share one list,
  // owned by the reader.
  std::span<const std::string> marker_labels;
  PartMask parts = 0;             // parts that have fragments
  std::uint32_t block_count = 0;  // fragments per part: ceil(frame_count / fragment_frames)
  // Index into fragments() of each part's first fragment, format::kNoFragment when absent.
  std::array<std::uint32_t, kBodyPartCount> part_first{};
  std::uint32_t block_first = 0;  // version 2: index into blocks() of block 0
};

// A problem verify() found: `where` names the section or fragment, `what` says what is wrong.
struct VerifyIssue {
  ErrorCode code = ErrorCode::checksum;
  std::string where;
  std::string what;
};

class PackReader {
 public:
  // Maps `path` read-only (MAP_PRIVATE) and checks it; the reader keeps the mapping and the file
  // descriptor (for pread by a streaming thread) until it is destroyed.
  static Result<PackReader> open(const std::filesystem::path& path);
  // Checks `bytes` and reads from them without a copy: they must outlive the reader.
  static Result<PackReader> from_bytes(std::span<const std::byte> bytes);

  PackReader(PackReader&& other) noexcept;
  PackReader& operator=(PackReader&& other) noexcept;
  PackReader(const PackReader&) = delete;
  PackReader& operator=(const PackReader&) = delete;
  ~PackReader();

  // Versions this reader accepts (1 and 2).
  static std::span<const std::uint32_t> supported_versions();

  std::uint32_t format_version() const { return version_; }
  std::uint32_t page_size() const { return page_size_; }
  std::uint32_t flags() const { return flags_; }
  std::span<const SectionInfo> sections() const { return sections_; }
  // The whole file (mapped or given).
  std::span<const std::byte> bytes() const { return bytes_; }
  // File descriptor of the opened file, -1 for from_bytes.
  int native_handle() const { return fd_; }

  const Skeleton& skeleton() const { return skeleton_; }
  // Per joint, 1 when the joint's translation is animated (stored in fragments), else 0.
  std::span<const std::uint8_t> animated_translation() const { return animated_translation_; }
  // Length unit of offsets and translations, as the manifest states it ("cm").
  std::string_view unit() const { return unit_; }
  // Joints of a leaf part in joint-index order, and the subset with animated translation: the
  // layout of that part's fragments.
  std::span<const std::uint16_t> part_joints(BodyPart part) const;
  std::span<const std::uint16_t> part_translated_joints(BodyPart part) const;

  // The opaque semantic-index and face blobs, as the writer stored them.
  std::span<const std::byte> index_section() const { return index_; }
  std::span<const std::byte> face_section() const { return face_; }

  std::uint32_t fragment_frames() const { return fragment_frames_; }
  std::span<const SequenceInfo> sequences() const { return sequences_; }
  // Index of the sequence named `name`.
  std::optional<std::uint32_t> find_sequence(std::string_view name) const;
  // All fragments, sequence by sequence, part by part (ascending BodyPart), block by block.
  RecordView<FragmentInfo> fragments() const;
  // Fragment `index` (< fragments().size()).
  FragmentInfo fragment(std::uint32_t index) const;
  // The records found damaged at open, in fragments() order; empty for a sound pack.
  std::span<const FragmentDamage> damaged_fragments() const { return damage_; }
  // The damage of fragment `index`, nullptr when its record is sound (or there is no such fragment).
  const FragmentDamage* fragment_damage(std::uint32_t index) const;
  // Version 2: every block extent, sequence by sequence, block by block (empty for version 1).
  RecordView<BlockInfo> blocks() const;
  // Version 2: the extent of block `block` of `sequence`; nullopt for version 1 or no such block.
  std::optional<BlockInfo> block_extent(std::uint32_t sequence, std::uint32_t block) const;
  // The fragment table of one part of one sequence (empty when the part has none).
  RecordView<FragmentInfo> fragments(std::uint32_t sequence, BodyPart part) const;
  // Index into fragments() of the fragment holding `frame`, in O(1); nullopt when the sequence,
  // part or frame does not exist.
  std::optional<std::uint32_t> fragment_index(std::uint32_t sequence, BodyPart part,
                                              std::uint32_t frame) const;

  // The counts a FragmentView must state to decode fragment `index` (spans left empty).
  FragmentView fragment_shape(std::uint32_t index) const;
  // Buffer sizes (in elements) that fit every fragment of this pack: for sizing pools once, without
  // reading the fragment records. payload_bytes leaves out damaged records (their size is not to be
  // believed).
  struct MaxShape {
    std::size_t rotations = 0, translations = 0, markers = 0, payload_bytes = 0;
    std::size_t block_bytes = 0;  // version 2: the largest sound block extent (0 for version 1)
    // Per part, the largest counts of its fragments (spans empty; frame_count 0 for a part with
    // none): what one slot must hold for any fragment of that part.
    std::array<FragmentView, kBodyPartCount> part_shapes{};
  };
  MaxShape max_fragment_shape() const;

  // The payload of fragment k of (sequence, part), after bounds and checksum checks. These and the
  // check/decode functions below return the FragmentDamage's error for a damaged record.
  Result<std::span<const std::byte>> fragment_payload(std::uint32_t sequence, BodyPart part,
                                                      std::uint32_t k) const;
  Result<std::span<const std::byte>> fragment_payload(std::uint32_t index) const;
  // Checks that `payload` (read elsewhere, e.g. by pread into a pool buffer) is fragment `index`'s.
  Result<void> check_payload(std::uint32_t index, std::span<const std::byte> payload) const;
  // Checks and decodes fragment k of (sequence, part) into `out`, whose counts must match
  // fragment_shape().
  Result<void> decode_fragment(std::uint32_t sequence, BodyPart part, std::uint32_t k,
                               const FragmentView& out) const;
  Result<void> decode_fragment(std::uint32_t index, const FragmentView& out) const;
  // Checks and decodes a payload read elsewhere as fragment `index`.
  Result<void> decode_payload(std::uint32_t index, std::span<const std::byte> payload,
                              const FragmentView& out) const;
  // As decode_payload, frames [range.first, range.first + range.count) of the fragment only
  // (decode_fragment_frames in fragment_codec.h): out's counts must match fragment_shape(), its
  // spans hold range.count frames, frame range.first + i in row i. mismatch when the range is empty
  // or not inside the fragment.
  Result<void> decode_payload_frames(std::uint32_t index, std::span<const std::byte> payload,
                                     const FragmentView& out, FrameRange range) const;

  // Gives the mapped pages of the fragment and block tables back to the page cache (they are read
  // again on access); a no-op for from_bytes. Safe to call from any thread.
  void release_table_pages() const;

  // "fragment seq 2 'take02' part RightFingers #3 @byte 81920".
  std::string fragment_where(std::uint32_t index) const;

  // Checks what open() leaves for later: the fragments section checksum, every fragment checksum,
  // that padding is zero, and that every fragment decodes; each damaged record is one issue (its
  // FragmentDamage's error). Empty when the pack is sound.
  std::vector<VerifyIssue> verify() const;

 private:
  PackReader() = default;
  // Each parse_ function reads and checks one part of the pack through format's record layouts and
  // stops at the first problem with an Error naming the section (and the byte where it helps).
  Result<void> parse(std::span<const std::byte> bytes);
  Result<void> parse_header();
  Result<void> parse_directory();
  Result<void> parse_skeleton(std::span<const std::byte> s);
  Result<void> parse_joints(std::span<const std::byte> s, const format::SkeletonLayout& layout);
  Result<void> parse_end_sites(std::span<const std::byte> s, const format::SkeletonLayout& layout);
  // The sequences section: its header, each sequence record (its marker labels and the first
  // fragment of each part), then each fragment record's part and frames.
  struct SequencesCursor;
  Result<void> parse_sequences(std::span<const std::byte> s);
  Result<SequencesCursor> parse_sequences_header(std::span<const std::byte> s);
  Result<void> parse_sequence_record(std::span<const std::byte> s, std::uint32_t i, SequencesCursor& c);
  Result<void> parse_marker_labels(std::span<const std::byte> s, const format::SequencesLayout& layout,
                                   std::uint32_t first, std::uint32_t count, SequenceInfo& q);
  Result<void> parse_part_firsts(std::span<const std::byte> s, std::size_t at, const std::string& sw,
                                 SequencesCursor& c, SequenceInfo& q);
  Result<void> parse_fragment_records(std::span<const std::byte> s, const format::SequencesLayout& layout);
  Result<void> parse_fragment_record(std::span<const std::byte> s, const format::SequencesLayout& layout,
                                     std::uint32_t sequence, BodyPart part, std::uint32_t b);
  const SectionInfo& section(format::SectionId id) const { return sections_[format::section_index(id)]; }
  // The payload locations, after parse_sequences has read the records: version 1 and version 2.
  Result<void> locate_v1(std::uint64_t frags_at);
  Result<void> locate_v2(std::span<const std::byte> s, std::uint64_t frags_at, std::uint64_t blocks_at);
  // Marks every sound fragment of block `b` (index into blocks_) damaged with `what`.
  void mark_block_damaged(std::size_t b, std::uint64_t record_at, ErrorCode code, const std::string& what);
  // True when every sound fragment of block `b` has its payload's checksum.
  bool block_checksums_ok(std::size_t b) const;
  // After the checks: keeps the damage as bits, drops the parsed records (they are read from the
  // tables again on access) and the mapped table pages.
  void settle();
  BlockInfo block(std::size_t index) const;
  static FragmentInfo fragment_at(const void* self, std::size_t index);
  static BlockInfo block_at(const void* self, std::size_t index);
  std::string section_where(format::SectionId id) const;
  // Marks fragment `index` (record at absolute byte `record_at`) damaged with `what`.
  void mark_damaged(std::uint32_t index, std::uint64_t record_at, ErrorCode code, std::string what);
  // "fragment seq S 'name' part P #K", without the (untrusted) payload offset.
  std::string fragment_label(std::uint32_t index) const;
  void release();

  std::string source_;  // file name for error locations, empty for from_bytes
  void* map_ = nullptr;
  std::size_t map_size_ = 0;
  int fd_ = -1;

  std::span<const std::byte> bytes_;
  std::uint32_t version_ = 0;
  std::uint32_t page_size_ = 0;
  std::uint32_t flags_ = 0;
  std::vector<SectionInfo> sections_;
  std::span<const std::byte> strings_, index_, face_;
  std::uint64_t fragments_offset_ = 0, fragments_size_ = 0, fragments_checksum_ = 0;

  Skeleton skeleton_;
  std::vector<std::uint8_t> animated_translation_;
  std::string unit_;
  std::array<std::vector<std::uint16_t>, kBodyPartCount> part_joints_;
  std::array<std::vector<std::uint16_t>, kBodyPartCount> part_translated_;

  std::uint32_t fragment_frames_ = 0;
  std::vector<SequenceInfo> sequences_;
  // While open() checks the pack: every record, parsed. Afterwards empty; the records are read
  // from `records_` (the sequences section) on access.
  std::vector<FragmentInfo> fragments_;
  std::vector<BlockInfo> blocks_;
  std::span<const std::byte> records_;        // the sequences section
  std::size_t frags_at_ = 0, blocks_at_ = 0;  // within records_
  std::uint32_t fragment_count_ = 0, block_count_ = 0;
  std::vector<std::uint32_t> sequence_first_fragment_;           // per sequence, for fragment -> sequence
  std::vector<std::uint64_t> fragment_damaged_, block_damaged_;  // bit sets
  MaxShape max_shape_;
  std::vector<FragmentDamage> damage_;
  // The distinct marker-label lists that SequenceInfo::marker_labels point into (a list's buffer
  // never moves once made).
  std::vector<std::vector<std::string>> label_lists_;
};

}  // namespace signcom::pack
