#include "signcom/pack/pack_reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>

#include "signcom/core/strfmt.h"

namespace signcom::pack {

namespace {

using format::get;
using format::SectionId;

constexpr std::uint32_t kSupportedVersions[] = {format::kVersion1, format::kVersion2};

// True when [offset, offset + size) lies within [0, limit), without overflow.
bool in_bounds(std::uint64_t offset, std::uint64_t size, std::uint64_t limit) {
  return offset <= limit && size <= limit - offset;
}

std::uint64_t hash(std::span<const std::byte> bytes) {
  return XXH3_64bits(bytes.data(), bytes.size());
}

std::string hex(std::uint64_t v) {
  return strfmt("0x{:016x}", v);
}

std::string versions_text() {
  std::string s;
  for (std::uint32_t v : kSupportedVersions) s += (s.empty() ? "" : ", ") + std::to_string(v);
  return s;
}

}  // namespace

std::span<const std::uint32_t> PackReader::supported_versions() {
  return kSupportedVersions;
}

PackReader::PackReader(PackReader&& other) noexcept {
  *this = std::move(other);
}

PackReader& PackReader::operator=(PackReader&& other) noexcept {
  if (this != &other) {
    release();
    source_ = std::move(other.source_);
    map_ = std::exchange(other.map_, nullptr);
    map_size_ = std::exchange(other.map_size_, 0);
    fd_ = std::exchange(other.fd_, -1);
    bytes_ = std::exchange(other.bytes_, {});
    version_ = other.version_;
    page_size_ = other.page_size_;
    flags_ = other.flags_;
    sections_ = std::move(other.sections_);
    strings_ = other.strings_;
    index_ = other.index_;
    face_ = other.face_;
    fragments_offset_ = other.fragments_offset_;
    fragments_size_ = other.fragments_size_;
    fragments_checksum_ = other.fragments_checksum_;
    skeleton_ = std::move(other.skeleton_);
    animated_translation_ = std::move(other.animated_translation_);
    unit_ = std::move(other.unit_);
    part_joints_ = std::move(other.part_joints_);
    part_translated_ = std::move(other.part_translated_);
    fragment_frames_ = other.fragment_frames_;
    sequences_ = std::move(other.sequences_);
    fragments_ = std::move(other.fragments_);
    blocks_ = std::move(other.blocks_);
    records_ = other.records_;
    frags_at_ = other.frags_at_;
    blocks_at_ = other.blocks_at_;
    fragment_count_ = other.fragment_count_;
    block_count_ = other.block_count_;
    sequence_first_fragment_ = std::move(other.sequence_first_fragment_);
    fragment_damaged_ = std::move(other.fragment_damaged_);
    block_damaged_ = std::move(other.block_damaged_);
    max_shape_ = other.max_shape_;
    damage_ = std::move(other.damage_);
    label_lists_ = std::move(other.label_lists_);
  }
  return *this;
}

PackReader::~PackReader() {
  release();
}

void PackReader::release() {
  if (map_ != nullptr) ::munmap(map_, map_size_);
  if (fd_ >= 0) ::close(fd_);
  map_ = nullptr;
  map_size_ = 0;
  fd_ = -1;
  bytes_ = {};
}

Result<PackReader> PackReader::open(const std::filesystem::path& path) {
  PackReader r;
  r.source_ = path.string();
  r.fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (r.fd_ < 0) return fail(ErrorCode::io, r.source_, strfmt("cannot open: {}", std::strerror(errno)));
  struct stat st {};
  if (::fstat(r.fd_, &st) != 0)
    return fail(ErrorCode::io, r.source_, strfmt("cannot stat: {}", std::strerror(errno)));
  if (!S_ISREG(st.st_mode)) return fail(ErrorCode::io, r.source_, "not a regular file");
  const auto size = static_cast<std::size_t>(st.st_size);
  std::span<const std::byte> bytes;
  if (size > 0) {
    void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, r.fd_, 0);
    if (m == MAP_FAILED)
      return fail(ErrorCode::io, r.source_, strfmt("cannot mmap: {}", std::strerror(errno)));
    r.map_ = m;
    r.map_size_ = size;
    bytes = {static_cast<const std::byte*>(m), size};
  }
  if (auto ok = r.parse(bytes); !ok) return std::unexpected(std::move(ok.error()));
  return r;
}

Result<PackReader> PackReader::from_bytes(std::span<const std::byte> bytes) {
  PackReader r;
  if (auto ok = r.parse(bytes); !ok) return std::unexpected(std::move(ok.error()));
  return r;
}

std::string PackReader::section_where(SectionId id) const {
  std::string w = strfmt("pack section '{}'", format::section_name(id));
  return source_.empty() ? w : source_ + ": " + w;
}

Result<void> PackReader::parse(std::span<const std::byte> bytes) {
  bytes_ = bytes;
  if (auto ok = parse_header(); !ok) return ok;
  if (auto ok = parse_directory(); !ok) return ok;
  const SectionInfo& skeleton = section(SectionId::skeleton);
  const SectionInfo& sequences = section(SectionId::sequences);
  if (auto ok = parse_skeleton(bytes.subspan(skeleton.offset, skeleton.size)); !ok) return ok;
  if (auto ok = parse_sequences(bytes.subspan(sequences.offset, sequences.size)); !ok) return ok;
  settle();
  return {};
}

Result<void> PackReader::parse_header() {
  using namespace format;
  using H = HeaderLayout;
  const std::span<const std::byte> bytes = bytes_;
  const std::string where = source_.empty() ? "pack header" : source_ + ": pack header";
  if (bytes.size() < H::kSize)
    return fail(ErrorCode::truncated, where,
                strfmt("file has {} bytes, a pack header needs at least {}", bytes.size(), H::kSize));
  if (std::memcmp(bytes.data() + H::magic.at, kMagic, H::magic.width) != 0)
    return fail(ErrorCode::bad_magic, where,
                strfmt("found magic {:02x} {:02x} {:02x} {:02x}, expected \"SCPK\"",
                       std::to_integer<unsigned>(bytes[0]), std::to_integer<unsigned>(bytes[1]),
                       std::to_integer<unsigned>(bytes[2]), std::to_integer<unsigned>(bytes[3])));
  version_ = get(bytes, 0, H::version);
  if (std::ranges::find(kSupportedVersions, version_) == std::end(kSupportedVersions))
    return fail(
        ErrorCode::bad_version, where,
        strfmt("pack format version {}, this reader supports versions {}", version_, versions_text()));
  page_size_ = get(bytes, 0, H::page_size);
  if (page_size_ != kPageSize)
    return fail(ErrorCode::unsupported, where,
                strfmt("page size {}, this reader supports {}", page_size_, kPageSize));
  flags_ = get(bytes, 0, H::flags);
  if (flags_ != 0)
    return fail(ErrorCode::unsupported, where,
                strfmt("flags {:#x}, version {} defines none", flags_, version_));
  const auto section_count = get(bytes, 0, H::section_count);
  if (section_count != kSectionCount)
    return fail(ErrorCode::bad_value, where,
                strfmt("{} sections, version {} has {}", section_count, version_, kSectionCount));
  if (bytes.size() < kHeaderSize)
    return fail(ErrorCode::truncated, where,
                strfmt("file has {} bytes, the header and directory need {}", bytes.size(), kHeaderSize));
  std::array<std::byte, kHeaderSize> h;
  std::memcpy(h.data(), bytes.data(), kHeaderSize);
  std::memset(h.data() + H::checksum.at, 0, H::checksum.width);
  const auto stored = get(bytes, 0, H::checksum);
  const std::uint64_t computed = hash(h);
  if (stored != computed)
    return fail(ErrorCode::checksum, where,
                strfmt("header checksum {} stored, {} computed", hex(stored), hex(computed)));
  if (get(bytes, 0, H::reserved0) != 0 || get(bytes, 0, H::reserved1) != 0)
    return fail(ErrorCode::bad_value, where, "reserved header fields are not zero");
  const auto file_size = get(bytes, 0, H::file_size);
  if (bytes.size() < file_size)
    return fail(ErrorCode::truncated, where,
                strfmt("file has {} bytes, the header says {}", bytes.size(), file_size));
  if (bytes.size() > file_size)
    return fail(ErrorCode::bad_value, where,
                strfmt("file has {} bytes, the header says {}: trailing bytes", bytes.size(), file_size));
  return {};
}

Result<void> PackReader::parse_directory() {
  using namespace format;
  using D = DirectoryEntryLayout;
  const std::uint64_t file_size = bytes_.size();
  std::uint64_t prev_end = kHeaderSize;
  sections_.clear();
  for (const SectionId expected_id : kSectionOrder) {
    const std::size_t at = directory_entry_at(expected_id);
    const auto i = static_cast<std::uint32_t>(section_index(expected_id));
    const auto id = get(bytes_, at, D::id);
    const std::string where = section_where(expected_id);
    if (id != static_cast<std::uint32_t>(expected_id))
      return fail(ErrorCode::bad_value, where,
                  strfmt("directory entry {} has section id {}, expected {}", i, id, i + 1));
    if (get(bytes_, at, D::reserved) != 0)
      return fail(ErrorCode::bad_value, where, "reserved directory field is not zero");
    const SectionInfo s{expected_id, get(bytes_, at, D::offset), get(bytes_, at, D::size),
                        get(bytes_, at, D::checksum)};
    const bool is_fragments = expected_id == SectionId::fragments;
    const std::uint64_t expected = section_start(expected_id, prev_end, version_);
    if (s.offset != expected)
      return fail(ErrorCode::bad_value, where,
                  strfmt("section starts at byte {}, expected {}", s.offset, expected));
    if (!in_bounds(s.offset, s.size, file_size))
      return fail(
          ErrorCode::out_of_bounds, where,
          strfmt("section [{}, +{}) ends past the end of the file ({} bytes)", s.offset, s.size, file_size));
    if (is_fragments && s.offset + s.size != file_size)
      return fail(
          ErrorCode::bad_value, where,
          strfmt("section ends at byte {}, expected the end of the file ({})", s.offset + s.size, file_size));
    for (std::uint64_t b = prev_end; b < s.offset; ++b)
      if (bytes_[b] != std::byte{0})
        return fail(ErrorCode::bad_value, where,
                    strfmt("nonzero padding byte before the section @byte {}", b));
    if (!is_fragments) {
      const std::uint64_t computed = hash(bytes_.subspan(s.offset, s.size));
      if (computed != s.checksum)
        return fail(ErrorCode::checksum, where,
                    strfmt("checksum {} stored, {} computed", hex(s.checksum), hex(computed)));
    }
    prev_end = s.offset + s.size;
    sections_.push_back(s);
  }
  strings_ = bytes_.subspan(section(SectionId::strings).offset, section(SectionId::strings).size);
  index_ = bytes_.subspan(section(SectionId::index).offset, section(SectionId::index).size);
  face_ = bytes_.subspan(section(SectionId::face).offset, section(SectionId::face).size);
  fragments_offset_ = section(SectionId::fragments).offset;
  fragments_size_ = section(SectionId::fragments).size;
  fragments_checksum_ = section(SectionId::fragments).checksum;
  return {};
}

namespace {

// Reads the StringRef at byte `at` of `s` from `strings`.
Result<std::string> string_at(std::span<const std::byte> s, std::size_t at,
                              std::span<const std::byte> strings, const std::string& where,
                              std::string_view what) {
  const format::StringRef ref = format::load_ref(s, at);
  if (!in_bounds(ref.offset, ref.length, strings.size()))
    return fail(ErrorCode::out_of_bounds, where,
                strfmt("{} string [{}, +{}) lies outside the strings section ({} bytes) @byte {}", what,
                       ref.offset, ref.length, strings.size(), at));
  return std::string(reinterpret_cast<const char*>(strings.data()) + ref.offset, ref.length);
}

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The three floats of field `f` of the record at `record`.
glm::vec3 get_vec3(std::span<const std::byte> s, std::size_t record, format::Field<float, 3> f) {
  return {format::get(s, record, f, 0), format::get(s, record, f, 1), format::get(s, record, f, 2)};
}

}  // namespace

Result<void> PackReader::parse_skeleton(std::span<const std::byte> s) {
  using namespace format;
  using H = SkeletonHeaderLayout;
  const std::string where = section_where(SectionId::skeleton);
  if (s.size() < H::kSize)
    return fail(ErrorCode::truncated, where,
                strfmt("section has {} bytes, expected at least {}", s.size(), H::kSize));
  const SkeletonLayout layout{get(s, 0, H::joint_count), get(s, 0, H::end_site_count)};
  const auto joints = static_cast<std::uint32_t>(layout.joint_count);
  const auto ends = static_cast<std::uint32_t>(layout.end_site_count);
  if (joints == 0 || joints > kMaxJoints)
    return fail(ErrorCode::bad_value, where, strfmt("{} joints, expected 1 to {}", joints, kMaxJoints));
  if (s.size() != layout.size())
    return fail(ErrorCode::bad_value, where,
                strfmt("section has {} bytes, {} joints and {} end sites need {}", s.size(), joints, ends,
                       layout.size()));
  auto unit = string_at(s, H::unit.at, strings_, where, "unit");
  if (!unit) return std::unexpected(unit.error());
  unit_ = std::move(*unit);
  skeleton_ = Skeleton{};
  if (auto ok = parse_joints(s, layout); !ok) return ok;
  if (auto ok = parse_end_sites(s, layout); !ok) return ok;
  assert(skeleton_.is_valid());
  for (auto& v : part_joints_) v.clear();
  for (auto& v : part_translated_) v.clear();
  for (std::uint32_t j = 0; j < joints; ++j) {
    const auto p = static_cast<std::size_t>(skeleton_.parts[j]);
    part_joints_[p].push_back(static_cast<std::uint16_t>(j));
    if (animated_translation_[j] != 0) part_translated_[p].push_back(static_cast<std::uint16_t>(j));
  }
  return {};
}

Result<void> PackReader::parse_joints(std::span<const std::byte> s, const format::SkeletonLayout& layout) {
  using namespace format;
  using R = JointRecordLayout;
  const std::string where = section_where(SectionId::skeleton);
  Skeleton& k = skeleton_;
  const auto joints = static_cast<std::uint32_t>(layout.joint_count);
  animated_translation_.assign(joints, 0);
  for (std::uint32_t j = 0; j < joints; ++j) {
    const std::size_t at = layout.joint_at(j);
    auto name = string_at(s, at + R::name.at, strings_, where, "joint name");
    if (!name) return std::unexpected(name.error());
    const auto parent = get(s, at, R::parent);
    const auto part = get(s, at, R::part);
    const auto flags = get(s, at, R::flags);
    const glm::vec3 offset = get_vec3(s, at, R::bind_offset);
    const bool parent_ok =
        j == 0 ? parent == kNoParent : parent >= 0 && static_cast<std::uint32_t>(parent) < j;
    if (!parent_ok)
      return fail(ErrorCode::bad_value, where,
                  strfmt("joint {} '{}' has parent {}, expected {}", j, *name, parent,
                         j == 0 ? "-1" : "a smaller joint index"));
    if (part >= static_cast<std::uint8_t>(BodyPart::Face))
      return fail(ErrorCode::bad_value, where,
                  strfmt("joint {} '{}' has body part {}, expected a leaf part with joints (0 to {})", j,
                         *name, part, static_cast<int>(BodyPart::Face) - 1));
    if ((flags & ~kJointAnimatedTranslation) != 0)
      return fail(ErrorCode::bad_value, where,
                  strfmt("joint {} '{}' has unknown flags {:#x}", j, *name, flags));
    if (!finite(offset))
      return fail(ErrorCode::bad_value, where,
                  strfmt("joint {} '{}' has a non-finite bind offset", j, *name));
    k.names.push_back(std::move(*name));
    k.parents.push_back(parent);
    k.parts.push_back(static_cast<BodyPart>(part));
    k.offsets.push_back(offset);
    animated_translation_[j] = flags & kJointAnimatedTranslation;
  }
  return {};
}

Result<void> PackReader::parse_end_sites(std::span<const std::byte> s, const format::SkeletonLayout& layout) {
  using namespace format;
  using R = EndSiteRecordLayout;
  const std::string where = section_where(SectionId::skeleton);
  const auto joints = static_cast<std::uint32_t>(layout.joint_count);
  for (std::uint32_t e = 0; e < layout.end_site_count; ++e) {
    const std::size_t at = layout.end_site_at(e);
    const auto parent = get(s, at, R::parent);
    const glm::vec3 offset = get_vec3(s, at, R::offset);
    if (parent < 0 || static_cast<std::uint32_t>(parent) >= joints)
      return fail(ErrorCode::bad_value, where,
                  strfmt("end site {} has parent {}, expected 0 to {}", e, parent, joints - 1));
    if (get(s, at, R::reserved) != 0)
      return fail(ErrorCode::bad_value, where, strfmt("end site {}: reserved field is not zero", e));
    if (!finite(offset))
      return fail(ErrorCode::bad_value, where, strfmt("end site {} has a non-finite offset", e));
    skeleton_.end_sites.push_back({parent, offset});
  }
  return {};
}

// The sequences section's counts, and the running totals the records are checked against while
// they are read: each sequence's first marker label, fragment and block are the totals before it.
struct PackReader::SequencesCursor {
  format::SequencesLayout layout;  // block_count 0 until the sequence records are read
  PartMask joint_parts = 0;        // the parts that have joints in the skeleton
  std::size_t max_part_joints = 0;
  std::uint32_t next_label = 0;
  std::uint64_t next_fragment = 0, next_block = 0;
};

Result<void> PackReader::parse_sequences(std::span<const std::byte> s) {
  using namespace format;
  const std::string where = section_where(SectionId::sequences);
  auto cursor = parse_sequences_header(s);
  if (!cursor) return std::unexpected(std::move(cursor.error()));
  SequencesCursor& c = *cursor;
  SequencesLayout& layout = c.layout;
  sequences_.clear();
  sequences_.reserve(layout.sequence_count);
  for (std::uint32_t i = 0; i < layout.sequence_count; ++i)
    if (auto ok = parse_sequence_record(s, i, c); !ok) return ok;
  if (c.next_label != layout.marker_label_count || c.next_fragment != layout.fragment_count)
    return fail(ErrorCode::bad_value, where,
                strfmt("sequences use {} marker labels and {} fragments, the section has {} and {}",
                       c.next_label, c.next_fragment, layout.marker_label_count, layout.fragment_count));
  if (version_ != kVersion1) {
    layout.block_count = c.next_block;
    if (s.size() != layout.size())
      return fail(
          ErrorCode::bad_value, where,
          strfmt("section has {} bytes, {} sequences, {} marker labels, {} fragments and {} blocks need {}",
                 s.size(), layout.sequence_count, layout.marker_label_count, layout.fragment_count,
                 layout.block_count, layout.size()));
  }
  if (auto ok = parse_fragment_records(s, layout); !ok) return ok;
  if (version_ == kVersion1) return locate_v1(layout.fragment_at(0));
  return locate_v2(s, layout.fragment_at(0), layout.block_at(0));
}

Result<PackReader::SequencesCursor> PackReader::parse_sequences_header(std::span<const std::byte> s) {
  using namespace format;
  using H = SequencesHeaderLayout;
  const std::string where = section_where(SectionId::sequences);
  if (s.size() < H::kSize)
    return fail(ErrorCode::truncated, where,
                strfmt("section has {} bytes, expected at least {}", s.size(), H::kSize));
  SequencesCursor c;
  c.layout.sequence_count = get(s, 0, H::sequence_count);
  fragment_frames_ = get(s, 0, H::fragment_frames);
  c.layout.fragment_count = get(s, 0, H::fragment_count);
  c.layout.marker_label_count = get(s, 0, H::marker_label_count);
  if (fragment_frames_ == 0 || fragment_frames_ > kMaxFragmentFrames)
    return fail(ErrorCode::bad_value, where,
                strfmt("fragment_frames is {}, expected 1 to {}", fragment_frames_, kMaxFragmentFrames));
  // Version 2's block table follows; its length is known once the sequence records are read.
  const std::uint64_t blocks_at = c.layout.block_at(0);
  if (version_ == kVersion1 ? s.size() != blocks_at : s.size() < blocks_at)
    return fail(ErrorCode::bad_value, where,
                strfmt("section has {} bytes, {} sequences, {} marker labels and {} fragments need {}{}",
                       s.size(), c.layout.sequence_count, c.layout.marker_label_count,
                       c.layout.fragment_count, version_ == kVersion1 ? "" : "at least ", blocks_at));
  for (std::size_t p = 0; p < kBodyPartCount; ++p) {
    if (!part_joints_[p].empty()) c.joint_parts |= part_bit(static_cast<BodyPart>(p));
    c.max_part_joints = std::max(c.max_part_joints, part_joints_[p].size());
  }
  return c;
}

Result<void> PackReader::parse_sequence_record(std::span<const std::byte> s, std::uint32_t i,
                                               SequencesCursor& c) {
  using namespace format;
  using R = SequenceRecordLayout;
  const std::string where = section_where(SectionId::sequences);
  const std::size_t at = c.layout.sequence_at(i);
  SequenceInfo q;
  auto name = string_at(s, at + R::name.at, strings_, where, "sequence name");
  if (!name) return std::unexpected(name.error());
  q.name = std::move(*name);
  const std::string sw = strfmt("sequence {} '{}'", i, q.name);
  q.frame_count = get(s, at, R::frame_count);
  const auto markers = get(s, at, R::marker_count);
  q.rate = get(s, at, R::rate);
  const auto label_first = get(s, at, R::marker_label_first);
  q.block_count = get(s, at, R::block_count);
  if (q.frame_count == 0) return fail(ErrorCode::bad_value, where, sw + " has no frames");
  if (!std::isfinite(q.rate) || q.rate <= 0.0)
    return fail(ErrorCode::bad_value, where,
                strfmt("{} has rate {}, expected a positive number", sw, q.rate));
  if (markers > kMaxMarkers)
    return fail(ErrorCode::bad_value, where,
                strfmt("{} has {} markers, at most {}", sw, markers, kMaxMarkers));
  const std::uint64_t block_frames = std::min(fragment_frames_, q.frame_count);
  const std::uint64_t channels = std::max<std::uint64_t>(c.max_part_joints, markers);
  if (block_frames * channels > kMaxFragmentSamples)
    return fail(ErrorCode::bad_value, where,
                strfmt("{}: fragments of {} frames x {} channels exceed {} samples", sw, block_frames,
                       channels, kMaxFragmentSamples));
  const std::uint32_t blocks = (q.frame_count - 1) / fragment_frames_ + 1;
  q.block_first = static_cast<std::uint32_t>(c.next_block);
  c.next_block += blocks;
  if (q.block_count != blocks)
    return fail(ErrorCode::bad_value, where,
                strfmt("{} has {} fragments per part, {} frames in blocks of {} need {}", sw, q.block_count,
                       q.frame_count, fragment_frames_, blocks));
  const std::uint64_t label_count = c.layout.marker_label_count;
  if (label_first != c.next_label || markers > label_count - c.next_label)
    return fail(ErrorCode::bad_value, where,
                strfmt("{} marker labels [{}, +{}), expected to start at {} within {} labels", sw,
                       label_first, markers, c.next_label, label_count));
  if (auto ok = parse_marker_labels(s, c.layout, label_first, markers, q); !ok) return ok;
  c.next_label += markers;
  q.parts = c.joint_parts | (markers > 0 ? part_bit(BodyPart::Face) : PartMask{0});
  if (auto ok = parse_part_firsts(s, at, sw, c, q); !ok) return ok;
  sequences_.push_back(std::move(q));
  return {};
}

Result<void> PackReader::parse_marker_labels(std::span<const std::byte> s,
                                             const format::SequencesLayout& layout, std::uint32_t first,
                                             std::uint32_t count, SequenceInfo& q) {
  const std::string where = section_where(SectionId::sequences);
  std::vector<std::string> labels;
  labels.reserve(count);
  for (std::uint32_t m = 0; m < count; ++m) {
    auto label = string_at(s, layout.label_at(std::uint64_t{first} + m), strings_, where, "marker label");
    if (!label) return std::unexpected(label.error());
    labels.push_back(std::move(*label));
  }
  if (count > 0) {
    // Sequences with the same labels share one list.
    auto same = std::ranges::find(label_lists_, labels);
    if (same == label_lists_.end()) same = label_lists_.insert(label_lists_.end(), std::move(labels));
    q.marker_labels = *same;
  }
  return {};
}

Result<void> PackReader::parse_part_firsts(std::span<const std::byte> s, std::size_t at,
                                           const std::string& sw, SequencesCursor& c, SequenceInfo& q) {
  using namespace format;
  using R = SequenceRecordLayout;
  static_assert(R::part_first.count == kBodyPartCount);
  const std::string where = section_where(SectionId::sequences);
  const std::uint64_t frag_count = c.layout.fragment_count;
  for (std::size_t p = 0; p < kBodyPartCount; ++p) {
    const auto first = get(s, at, R::part_first, p);
    const auto part = static_cast<BodyPart>(p);
    const bool present = (q.parts & part_bit(part)) != 0;
    if (!present && first != kNoFragment)
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} part {} has fragment {}, expected none", sw, to_string(part), first));
    if (present && first != c.next_fragment)
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} part {} starts at fragment {}, expected {}", sw, to_string(part), first,
                         c.next_fragment));
    if (present) {
      c.next_fragment += q.block_count;
      if (c.next_fragment > frag_count)
        return fail(ErrorCode::bad_value, where,
                    strfmt("{} part {} needs fragments up to {}, the table has {}", sw, to_string(part),
                           c.next_fragment, frag_count));
    }
    q.part_first[p] = first;
  }
  return {};
}

Result<void> PackReader::parse_fragment_records(std::span<const std::byte> s,
                                                const format::SequencesLayout& layout) {
  // The records' structure: part and frames are the shapes readers size their buffers from and
  // stay strict. Offset and size only say where one payload lies: locate_v1 / locate_v2 check them.
  fragments_.clear();
  fragments_.reserve(layout.fragment_count);
  blocks_.clear();
  damage_.clear();
  records_ = s;
  frags_at_ = static_cast<std::size_t>(layout.fragment_at(0));
  blocks_at_ = static_cast<std::size_t>(layout.block_at(0));
  fragment_count_ = static_cast<std::uint32_t>(layout.fragment_count);
  block_count_ = static_cast<std::uint32_t>(layout.block_count);
  sequence_first_fragment_.clear();
  for (std::uint32_t i = 0; i < sequences_.size(); ++i) {
    const SequenceInfo& q = sequences_[i];
    sequence_first_fragment_.push_back(static_cast<std::uint32_t>(fragments_.size()));
    for (std::size_t p = 0; p < kBodyPartCount; ++p) {
      if ((q.parts & part_bit(static_cast<BodyPart>(p))) == 0) continue;
      for (std::uint32_t b = 0; b < q.block_count; ++b)
        if (auto ok = parse_fragment_record(s, layout, i, static_cast<BodyPart>(p), b); !ok) return ok;
    }
  }
  return {};
}

Result<void> PackReader::parse_fragment_record(std::span<const std::byte> s,
                                               const format::SequencesLayout& layout, std::uint32_t sequence,
                                               BodyPart part, std::uint32_t b) {
  using namespace format;
  using R = FragmentRecordLayout;
  const SequenceInfo& q = sequences_[sequence];
  const std::size_t index = fragments_.size();
  const std::size_t at = layout.fragment_at(index);
  FragmentInfo f;
  f.offset = get(s, at, R::offset);
  f.size = get(s, at, R::size);
  f.first_frame = get(s, at, R::first_frame);
  f.frame_count = get(s, at, R::frame_count);
  const auto stored_part = get(s, at, R::part);
  f.part = part;
  f.sequence = sequence;
  f.checksum = get(s, at, R::checksum);
  bool reserved_zero = true;
  for (std::size_t r = 0; r < R::reserved.count; ++r) reserved_zero &= get(s, at, R::reserved, r) == 0;
  const std::uint32_t first_frame = b * fragment_frames_;
  const std::uint32_t frames = std::min(fragment_frames_, q.frame_count - first_frame);
  fragments_.push_back(f);
  // Built only for an error: open() reads every record.
  const auto fw = [&] {
    return (source_.empty() ? "" : source_ + ": ") + fragment_where(static_cast<std::uint32_t>(index));
  };
  const auto p = static_cast<unsigned>(part);
  if (stored_part != p || !reserved_zero)
    return fail(ErrorCode::bad_value, fw(),
                strfmt("record says part {} (reserved bytes {}), expected part {}", stored_part,
                       reserved_zero ? "zero" : "not zero", p));
  if (f.first_frame != first_frame || f.frame_count != frames)
    return fail(
        ErrorCode::bad_value, fw(),
        strfmt("frames [{}, +{}), expected [{}, +{})", f.first_frame, f.frame_count, first_frame, frames));
  return {};
}

Result<void> PackReader::locate_v1(std::uint64_t frags_at) {
  using namespace format;
  // The expected layout is sequential: each payload at the padded end of the previous one. After a
  // damaged record the true end of its payload is unknown, so the next record may start anywhere at
  // or after the last trusted end.
  const std::uint64_t section_at = section(SectionId::sequences).offset;
  const std::uint64_t end = fragments_offset_ + fragments_size_;
  std::uint64_t next_offset = fragments_offset_;
  bool previous_sound = true;  // the record before (or the section start) fixes next_offset exactly
  for (std::size_t index = 0; index < fragments_.size(); ++index) {
    const FragmentInfo f = fragments_[index];
    const auto fi = static_cast<std::uint32_t>(index);
    const std::uint64_t record_at = section_at + frags_at + index * FragmentRecordLayout::kSize;
    if (f.size == 0) {
      mark_damaged(fi, record_at, ErrorCode::bad_value, "has an empty payload (size 0)");
    } else if (f.offset % page_size_ != 0) {
      mark_damaged(
          fi, record_at, ErrorCode::bad_value,
          strfmt("is misaligned (offset {} is not a multiple of the page size {})", f.offset, page_size_));
    } else if (f.offset < fragments_offset_) {
      mark_damaged(fi, record_at, ErrorCode::out_of_bounds,
                   strfmt("points before the fragments section (offset {}, the section starts at byte {})",
                          f.offset, fragments_offset_));
    } else if (!in_bounds(f.offset, f.size, end)) {
      mark_damaged(fi, record_at, ErrorCode::out_of_bounds,
                   strfmt("points past the end (offset {} + size {} > file size {})", f.offset, f.size, end));
    } else if (previous_sound && f.offset != next_offset && index > 0 && !fragments_[index - 1].damaged &&
               hash(bytes_.subspan(fragments_[index - 1].offset, fragments_[index - 1].size)) !=
                   fragments_[index - 1].checksum) {
      // The previous record disagrees with this offset and its payload fails its checksum: the
      // previous record is the wrong one (hashed only here, at no cost to a sound pack).
      const FragmentInfo& prev = fragments_[index - 1];
      mark_damaged(fi - 1, record_at - FragmentRecordLayout::kSize, ErrorCode::bad_value,
                   strfmt("disagrees with the next record (payload [{}, +{}) ends, padded, at byte {}, the "
                          "next payload is at byte {}) and fails its checksum",
                          prev.offset, prev.size, next_offset, f.offset));
      previous_sound = false;
      next_offset = prev.offset + page_size_;
    }
    if (!fragments_[index].damaged) {
      if (f.offset < next_offset) {
        mark_damaged(fi, record_at, ErrorCode::bad_value,
                     strfmt("overlaps the previous payload (offset {}, the previous payload and its "
                            "padding end at byte {})",
                            f.offset, next_offset));
      } else if (previous_sound && f.offset != next_offset) {
        mark_damaged(fi, record_at, ErrorCode::bad_value,
                     strfmt("leaves a gap (payload at byte {}, expected {})", f.offset, next_offset));
      } else {
        next_offset = align_up(f.offset + f.size, page_size_);
      }
    }
    previous_sound = !fragments_[index].damaged;
  }
  if (previous_sound && next_offset != end && !fragments_.empty()) {
    // The last record is sound by itself but its padded end is not the end of the file: the record
    // is wrong when its payload fails its checksum, otherwise the section is.
    const auto last = static_cast<std::uint32_t>(fragments_.size() - 1);
    const FragmentInfo& f = fragments_[last];
    if (hash(bytes_.subspan(f.offset, f.size)) != f.checksum) {
      mark_damaged(
          last, section_at + frags_at + std::uint64_t{last} * FragmentRecordLayout::kSize,
          ErrorCode::bad_value,
          strfmt("does not end the file (payload [{}, +{}) ends, padded, at byte {}, the file at {}) "
                 "and fails its checksum",
                 f.offset, f.size, next_offset, end));
      previous_sound = false;
    }
  }
  if (previous_sound && next_offset != end)
    return fail(ErrorCode::bad_value, section_where(SectionId::fragments),
                strfmt("fragments end at byte {}, the section at {}", next_offset, end));
  return {};
}

bool PackReader::block_checksums_ok(std::size_t b) const {
  const BlockInfo& blk = blocks_[b];
  const SequenceInfo& q = sequences_[blk.sequence];
  for (std::size_t p = 0; p < kBodyPartCount; ++p) {
    if (q.part_first[p] == format::kNoFragment) continue;
    const FragmentInfo& f = fragments_[q.part_first[p] + blk.block];
    if (!f.damaged && hash(bytes_.subspan(f.offset, f.size)) != f.checksum) return false;
  }
  return true;
}

void PackReader::mark_block_damaged(std::size_t b, std::uint64_t record_at, ErrorCode code,
                                    const std::string& what) {
  BlockInfo& blk = blocks_[b];
  blk.damaged = true;
  const SequenceInfo& q = sequences_[blk.sequence];
  for (std::size_t p = 0; p < kBodyPartCount; ++p) {
    if (q.part_first[p] == format::kNoFragment) continue;
    const std::uint32_t fi = q.part_first[p] + blk.block;
    if (!fragments_[fi].damaged) mark_damaged(fi, record_at, code, what);
  }
}

Result<void> PackReader::locate_v2(std::span<const std::byte> s, std::uint64_t frags_at,
                                   std::uint64_t blocks_at) {
  using namespace format;
  const std::string where = section_where(SectionId::sequences);
  const std::uint64_t section_at = section(SectionId::sequences).offset;
  const std::uint64_t end = fragments_offset_ + fragments_size_;
  // Blocks in file order (sequence, block): each extent where place_extent puts it after the end of
  // the previous one. After a damaged block the true end is unknown: the next extent may start at
  // any payload boundary at or after the last trusted end.
  std::uint64_t next = fragments_offset_;
  bool previous_sound = true;
  for (std::uint32_t i = 0; i < sequences_.size(); ++i) {
    const SequenceInfo& q = sequences_[i];
    for (std::uint32_t b = 0; b < q.block_count; ++b) {
      const std::size_t bi = blocks_.size();
      const std::size_t at = blocks_at + bi * BlockRecordLayout::kSize;
      const std::uint64_t record_at = section_at + at;
      BlockInfo blk;
      blk.offset = get(s, at, BlockRecordLayout::offset);
      blk.size = get(s, at, BlockRecordLayout::size);
      blk.sequence = i;
      blk.block = b;
      if (get(s, at, BlockRecordLayout::reserved) != 0)
        return fail(ErrorCode::bad_value, strfmt("{} @byte {}", where, record_at),
                    strfmt("block {} of sequence {} '{}': reserved field is not zero", b, i, q.name));
      blocks_.push_back(blk);
      auto damage = [&](std::size_t which, std::uint64_t rec, ErrorCode code, const std::string& what) {
        const BlockInfo& d = blocks_[which];
        mark_block_damaged(which, rec, code,
                           strfmt("in block {} of sequence {} '{}' [{}, +{}): the block's extent {}", d.block,
                                  d.sequence, sequences_[d.sequence].name, d.offset, d.size, what));
      };
      const std::uint64_t expected = place_extent(next, blk.size, page_size_);
      if (blk.size == 0) {
        damage(bi, record_at, ErrorCode::bad_value, "is empty (size 0)");
      } else if (blk.offset % kPayloadAlignment != 0) {
        damage(bi, record_at, ErrorCode::bad_value,
               strfmt("is misaligned (offset {} is not a multiple of {})", blk.offset, kPayloadAlignment));
      } else if (blk.offset < fragments_offset_) {
        damage(
            bi, record_at, ErrorCode::out_of_bounds,
            strfmt("points before the fragments section (the section starts at byte {})", fragments_offset_));
      } else if (!in_bounds(blk.offset, blk.size, end)) {
        damage(bi, record_at, ErrorCode::out_of_bounds,
               strfmt("points past the end (offset {} + size {} > file size {})", blk.offset, blk.size, end));
      } else if (previous_sound && blk.offset != expected && bi > 0 && !blocks_[bi - 1].damaged &&
                 !block_checksums_ok(bi - 1)) {
        // The previous extent disagrees with this one and its payloads fail their checksums: the
        // previous record is the wrong one (hashed only here, at no cost to a sound pack).
        damage(
            bi - 1, record_at - BlockRecordLayout::kSize, ErrorCode::bad_value,
            strfmt("disagrees with the next block's (which starts at byte {}, expected {}) and its payloads "
                   "fail their checksums",
                   blk.offset, expected));
        previous_sound = false;
        next = blocks_[bi - 1].offset + kPayloadAlignment;
      }
      if (!blocks_[bi].damaged) {
        if (blk.offset < next) {
          damage(bi, record_at, ErrorCode::bad_value,
                 strfmt("overlaps the previous block (which ends at byte {})", next));
        } else if (previous_sound && blk.offset != expected) {
          damage(bi, record_at, ErrorCode::bad_value, strfmt("leaves a gap (expected at byte {})", expected));
        }
      }
      if (!blocks_[bi].damaged) {
        // The block's payloads, parts ascending, back to back from the extent's start.
        const std::uint64_t block_end = blk.offset + blk.size;
        std::uint64_t part_next = blk.offset;
        bool part_sound = true;
        std::uint32_t last = kNoFragment;
        std::string extent_wrong;
        for (std::size_t p = 0; p < kBodyPartCount; ++p) {
          if (q.part_first[p] == kNoFragment) continue;
          const std::uint32_t fi = q.part_first[p] + b;
          const FragmentInfo& f = fragments_[fi];
          const std::uint64_t frec = section_at + frags_at + std::uint64_t{fi} * FragmentRecordLayout::kSize;
          const std::uint64_t want = align_up(part_next, kPayloadAlignment);
          if (f.size == 0) {
            mark_damaged(fi, frec, ErrorCode::bad_value, "has an empty payload (size 0)");
          } else if (f.offset % kPayloadAlignment != 0) {
            mark_damaged(
                fi, frec, ErrorCode::bad_value,
                strfmt("is misaligned (offset {} is not a multiple of {})", f.offset, kPayloadAlignment));
          } else if (f.offset >= blk.offset && f.offset < block_end && in_bounds(f.offset, f.size, end) &&
                     !in_bounds(f.offset, f.size, block_end) &&
                     hash(bytes_.subspan(f.offset, f.size)) == f.checksum) {
            // The payload starts inside the extent and checks where its record puts it: the
            // block's size is the wrong one.
            extent_wrong =
                strfmt("is shorter than its payloads (payload [{}, +{}) ends past it)", f.offset, f.size);
            break;
          } else if (f.offset < blk.offset || !in_bounds(f.offset, f.size, block_end)) {
            mark_damaged(fi, frec, ErrorCode::out_of_bounds,
                         strfmt("lies outside its block's extent (payload [{}, +{}), the block [{}, +{}))",
                                f.offset, f.size, blk.offset, blk.size));
          } else if (part_sound && f.offset != want && last != kNoFragment &&
                     hash(bytes_.subspan(fragments_[last].offset, fragments_[last].size)) !=
                         fragments_[last].checksum) {
            const FragmentInfo& prev = fragments_[last];
            mark_damaged(last, section_at + frags_at + std::uint64_t{last} * FragmentRecordLayout::kSize,
                         ErrorCode::bad_value,
                         strfmt("disagrees with the next record (payload [{}, +{}) ends at byte {}, the next "
                                "payload is at byte {}) and fails its checksum",
                                prev.offset, prev.size, want, f.offset));
            part_sound = false;
            part_next = prev.offset + kPayloadAlignment;
          }
          if (!f.damaged) {
            if (f.offset < part_next) {
              mark_damaged(
                  fi, frec, ErrorCode::bad_value,
                  strfmt("overlaps the previous payload (offset {}, the previous payload ends at byte {})",
                         f.offset, part_next));
            } else if (part_sound && f.offset != align_up(part_next, kPayloadAlignment)) {
              mark_damaged(fi, frec, ErrorCode::bad_value,
                           strfmt("leaves a gap (payload at byte {}, expected {})", f.offset,
                                  align_up(part_next, kPayloadAlignment)));
            } else {
              part_next = f.offset + f.size;
            }
          }
          part_sound = !f.damaged;
          last = fi;
        }
        if (!extent_wrong.empty()) {
          damage(bi, record_at, ErrorCode::bad_value, extent_wrong);
        } else if (part_sound && part_next != block_end) {
          // The last payload is sound by itself but does not end the extent: the payload's record is
          // wrong when it fails its checksum, otherwise the block's is.
          const FragmentInfo& f = fragments_[last];
          if (hash(bytes_.subspan(f.offset, f.size)) != f.checksum)
            mark_damaged(
                last, section_at + frags_at + std::uint64_t{last} * FragmentRecordLayout::kSize,
                ErrorCode::bad_value,
                strfmt("does not end its block (payload [{}, +{}), the block ends at byte {}) and fails "
                       "its checksum",
                       f.offset, f.size, block_end));
          else
            damage(bi, record_at, ErrorCode::bad_value,
                   strfmt("does not end where its last payload does (byte {})", part_next));
        }
      }
      if (!blocks_[bi].damaged) next = blk.offset + blk.size;
      previous_sound = !blocks_[bi].damaged;
    }
  }
  if (previous_sound && next != end && !blocks_.empty()) {
    const std::size_t last = blocks_.size() - 1;
    if (!block_checksums_ok(last)) {
      mark_block_damaged(
          last, section_at + blocks_at + last * BlockRecordLayout::kSize, ErrorCode::bad_value,
          strfmt("in block {} of sequence {} '{}' [{}, +{}): the block's extent does not end the "
                 "file (at byte {}) and its payloads fail their checksums",
                 blocks_[last].block, blocks_[last].sequence, sequences_[blocks_[last].sequence].name,
                 blocks_[last].offset, blocks_[last].size, end));
      previous_sound = false;
    }
  }
  std::ranges::sort(damage_, {}, &FragmentDamage::index);
  if (previous_sound && next != end)
    return fail(ErrorCode::bad_value, section_where(SectionId::fragments),
                strfmt("fragments end at byte {}, the section at {}", next, end));
  return {};
}

void PackReader::mark_damaged(std::uint32_t index, std::uint64_t record_at, ErrorCode code,
                              std::string what) {
  assert(index < fragments_.size() && !fragments_[index].damaged);
  fragments_[index].damaged = true;
  FragmentDamage d;
  d.index = index;
  d.record_at = record_at;
  d.error.code = code;
  d.error.where = strfmt("{} @byte {}", section_where(format::SectionId::sequences), record_at);
  d.error.message = fragment_label(index) + " " + what;
  damage_.push_back(std::move(d));
}

namespace {
bool test_bit(const std::vector<std::uint64_t>& bits, std::size_t i) {
  return (bits[i / 64] >> (i % 64) & 1) != 0;
}
}  // namespace

void PackReader::settle() {
  max_shape_ = MaxShape{};
  for (std::uint32_t i = 0; i < fragments_.size(); ++i) {
    const FragmentView v = fragment_shape(i);
    max_shape_.rotations = std::max(max_shape_.rotations, std::size_t{v.frame_count} * v.joint_count);
    max_shape_.translations =
        std::max(max_shape_.translations, std::size_t{v.frame_count} * v.translated_count);
    max_shape_.markers = std::max(max_shape_.markers, std::size_t{v.frame_count} * v.marker_count);
    if (!fragments_[i].damaged)
      max_shape_.payload_bytes = std::max<std::size_t>(max_shape_.payload_bytes, fragments_[i].size);
    FragmentView& m = max_shape_.part_shapes[static_cast<std::size_t>(fragments_[i].part)];
    m.frame_count = std::max(m.frame_count, v.frame_count);
    m.joint_count = std::max(m.joint_count, v.joint_count);
    m.translated_count = std::max(m.translated_count, v.translated_count);
    m.marker_count = std::max(m.marker_count, v.marker_count);
  }
  for (const BlockInfo& b : blocks_)
    if (!b.damaged) max_shape_.block_bytes = std::max<std::size_t>(max_shape_.block_bytes, b.size);
  fragment_damaged_.assign((fragments_.size() + 63) / 64, 0);
  for (std::size_t i = 0; i < fragments_.size(); ++i)
    if (fragments_[i].damaged) fragment_damaged_[i / 64] |= std::uint64_t{1} << (i % 64);
  block_damaged_.assign((blocks_.size() + 63) / 64, 0);
  for (std::size_t i = 0; i < blocks_.size(); ++i)
    if (blocks_[i].damaged) block_damaged_[i / 64] |= std::uint64_t{1} << (i % 64);
  std::vector<FragmentInfo>().swap(fragments_);  // (`= {}` would keep the capacity)
  std::vector<BlockInfo>().swap(blocks_);
  // The checks read every record through the mapping; the pages go back to the page cache.
  release_table_pages();
}

void PackReader::release_table_pages() const {
  // This process maps a page again when a record on it is read.
  if (map_ == nullptr || records_.empty()) return;
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto begin = reinterpret_cast<std::uintptr_t>(records_.data()) / page * page;
  const auto end = reinterpret_cast<std::uintptr_t>(records_.data() + records_.size());
  ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_DONTNEED);
}

FragmentInfo PackReader::fragment(std::uint32_t index) const {
  using namespace format;
  if (!fragments_.empty()) return fragments_[index];  // while open() checks the pack
  assert(index < fragment_count_);
  const std::size_t at = frags_at_ + std::size_t{index} * FragmentRecordLayout::kSize;
  FragmentInfo f;
  f.offset = get(records_, at, FragmentRecordLayout::offset);
  f.size = get(records_, at, FragmentRecordLayout::size);
  f.first_frame = get(records_, at, FragmentRecordLayout::first_frame);
  f.frame_count = get(records_, at, FragmentRecordLayout::frame_count);
  f.part = static_cast<BodyPart>(get(records_, at, FragmentRecordLayout::part));
  f.checksum = get(records_, at, FragmentRecordLayout::checksum);
  const auto it = std::ranges::upper_bound(sequence_first_fragment_, index);
  f.sequence = static_cast<std::uint32_t>(it - sequence_first_fragment_.begin()) - 1;
  f.damaged = test_bit(fragment_damaged_, index);
  return f;
}

BlockInfo PackReader::block(std::size_t index) const {
  using namespace format;
  if (!blocks_.empty()) return blocks_[index];
  assert(index < block_count_);
  const std::size_t at = blocks_at_ + index * BlockRecordLayout::kSize;
  BlockInfo b;
  b.offset = get(records_, at, BlockRecordLayout::offset);
  b.size = get(records_, at, BlockRecordLayout::size);
  // The sequence whose blocks hold `index`.
  const auto it =
      std::ranges::upper_bound(sequences_, static_cast<std::uint32_t>(index), {}, &SequenceInfo::block_first);
  b.sequence = static_cast<std::uint32_t>(it - sequences_.begin()) - 1;
  b.block = static_cast<std::uint32_t>(index) - sequences_[b.sequence].block_first;
  b.damaged = test_bit(block_damaged_, index);
  return b;
}

FragmentInfo PackReader::fragment_at(const void* self, std::size_t index) {
  return static_cast<const PackReader*>(self)->fragment(static_cast<std::uint32_t>(index));
}

BlockInfo PackReader::block_at(const void* self, std::size_t index) {
  return static_cast<const PackReader*>(self)->block(index);
}

RecordView<FragmentInfo> PackReader::fragments() const {
  return {this, &fragment_at, 0, fragment_count_};
}

RecordView<BlockInfo> PackReader::blocks() const {
  return {this, &block_at, 0, block_count_};
}

const FragmentDamage* PackReader::fragment_damage(std::uint32_t index) const {
  if (index >= fragment_count_ || !fragment(index).damaged) return nullptr;
  const auto it = std::ranges::lower_bound(damage_, index, {}, &FragmentDamage::index);
  return it != damage_.end() && it->index == index ? &*it : nullptr;
}

std::optional<BlockInfo> PackReader::block_extent(std::uint32_t sequence, std::uint32_t block_index) const {
  if (block_count_ == 0 || sequence >= sequences_.size() || block_index >= sequences_[sequence].block_count)
    return std::nullopt;
  return block(sequences_[sequence].block_first + block_index);
}

std::span<const std::uint16_t> PackReader::part_joints(BodyPart part) const {
  const auto p = static_cast<std::size_t>(part);
  return p < kBodyPartCount ? std::span<const std::uint16_t>(part_joints_[p])
                            : std::span<const std::uint16_t>{};
}

std::span<const std::uint16_t> PackReader::part_translated_joints(BodyPart part) const {
  const auto p = static_cast<std::size_t>(part);
  return p < kBodyPartCount ? std::span<const std::uint16_t>(part_translated_[p])
                            : std::span<const std::uint16_t>{};
}

std::optional<std::uint32_t> PackReader::find_sequence(std::string_view name) const {
  for (std::size_t i = 0; i < sequences_.size(); ++i)
    if (sequences_[i].name == name) return static_cast<std::uint32_t>(i);
  return std::nullopt;
}

RecordView<FragmentInfo> PackReader::fragments(std::uint32_t sequence, BodyPart part) const {
  const auto p = static_cast<std::size_t>(part);
  if (sequence >= sequences_.size() || p >= kBodyPartCount) return {};
  const SequenceInfo& q = sequences_[sequence];
  if (q.part_first[p] == format::kNoFragment) return {};
  return {this, &fragment_at, q.part_first[p], q.block_count};
}

std::optional<std::uint32_t> PackReader::fragment_index(std::uint32_t sequence, BodyPart part,
                                                        std::uint32_t frame) const {
  const auto p = static_cast<std::size_t>(part);
  if (sequence >= sequences_.size() || p >= kBodyPartCount) return std::nullopt;
  const SequenceInfo& q = sequences_[sequence];
  if (q.part_first[p] == format::kNoFragment || frame >= q.frame_count) return std::nullopt;
  return q.part_first[p] + frame / fragment_frames_;
}

FragmentView PackReader::fragment_shape(std::uint32_t index) const {
  assert(index < fragment_count_);
  const FragmentInfo f = fragment(index);
  FragmentView v;
  v.frame_count = f.frame_count;
  if (f.part == BodyPart::Face) {
    v.marker_count = static_cast<std::uint16_t>(sequences_[f.sequence].marker_labels.size());
  } else {
    v.joint_count = static_cast<std::uint16_t>(part_joints(f.part).size());
    v.translated_count = static_cast<std::uint16_t>(part_translated_joints(f.part).size());
  }
  return v;
}

PackReader::MaxShape PackReader::max_fragment_shape() const {
  return max_shape_;
}

std::string PackReader::fragment_where(std::uint32_t index) const {
  if (index >= fragment_count_) return strfmt("fragment #{}", index);
  return strfmt("{} @byte {}", fragment_label(index), fragment(index).offset);
}

std::string PackReader::fragment_label(std::uint32_t index) const {
  if (index >= fragment_count_) return strfmt("fragment #{}", index);
  const FragmentInfo f = fragment(index);
  const SequenceInfo& q = sequences_[f.sequence];
  return strfmt("fragment seq {} '{}' part {} #{}", f.sequence, q.name, to_string(f.part),
                f.first_frame / fragment_frames_);
}

Result<std::span<const std::byte>> PackReader::fragment_payload(std::uint32_t sequence, BodyPart part,
                                                                std::uint32_t k) const {
  const auto table = fragments(sequence, part);
  if (k >= table.size())
    return fail(ErrorCode::not_found, section_where(format::SectionId::sequences),
                strfmt("no fragment #{} of sequence {} part {} ({} fragments)", k, sequence, to_string(part),
                       table.size()));
  return fragment_payload(sequences_[sequence].part_first[static_cast<std::size_t>(part)] + k);
}

Result<std::span<const std::byte>> PackReader::fragment_payload(std::uint32_t index) const {
  if (index >= fragment_count_)
    return fail(ErrorCode::not_found, section_where(format::SectionId::sequences),
                strfmt("no fragment {} ({} fragments)", index, fragment_count_));
  if (const FragmentDamage* d = fragment_damage(index)) return std::unexpected(d->error);
  const FragmentInfo f = fragment(index);
  if (!in_bounds(f.offset, f.size, bytes_.size()))
    return fail(ErrorCode::out_of_bounds, fragment_where(index), "payload ends past the end of the file");
  const auto payload = bytes_.subspan(f.offset, f.size);
  if (auto ok = check_payload(index, payload); !ok) return std::unexpected(std::move(ok.error()));
  return payload;
}

Result<void> PackReader::check_payload(std::uint32_t index, std::span<const std::byte> payload) const {
  if (index >= fragment_count_)
    return fail(ErrorCode::not_found, section_where(format::SectionId::sequences),
                strfmt("no fragment {} ({} fragments)", index, fragment_count_));
  if (const FragmentDamage* d = fragment_damage(index)) return std::unexpected(d->error);
  const FragmentInfo f = fragment(index);
  if (payload.size() != f.size)
    return fail(ErrorCode::mismatch, fragment_where(index),
                strfmt("payload has {} bytes, the table says {}", payload.size(), f.size));
  const std::uint64_t computed = hash(payload);
  if (computed != f.checksum)
    return fail(ErrorCode::checksum, fragment_where(index),
                strfmt("checksum {} stored, {} computed", hex(f.checksum), hex(computed)));
  return {};
}

Result<void> PackReader::decode_fragment(std::uint32_t sequence, BodyPart part, std::uint32_t k,
                                         const FragmentView& out) const {
  const auto table = fragments(sequence, part);
  if (k >= table.size())
    return fail(ErrorCode::not_found, section_where(format::SectionId::sequences),
                strfmt("no fragment #{} of sequence {} part {} ({} fragments)", k, sequence, to_string(part),
                       table.size()));
  return decode_fragment(sequences_[sequence].part_first[static_cast<std::size_t>(part)] + k, out);
}

Result<void> PackReader::decode_fragment(std::uint32_t index, const FragmentView& out) const {
  auto payload = fragment_payload(index);
  if (!payload) return std::unexpected(std::move(payload.error()));
  return decode_payload(index, *payload, out);
}

Result<void> PackReader::decode_payload(std::uint32_t index, std::span<const std::byte> payload,
                                        const FragmentView& out) const {
  return decode_payload_frames(index, payload, out, FrameRange{0, out.frame_count});
}

Result<void> PackReader::decode_payload_frames(std::uint32_t index, std::span<const std::byte> payload,
                                               const FragmentView& out, FrameRange range) const {
  if (auto ok = check_payload(index, payload); !ok) return ok;
  const FragmentView shape = fragment_shape(index);
  if (out.frame_count != shape.frame_count || out.joint_count != shape.joint_count ||
      out.translated_count != shape.translated_count || out.marker_count != shape.marker_count)
    return fail(ErrorCode::mismatch, fragment_where(index),
                strfmt("caller expects {} frames, {} joints, {} translated, {} markers; the fragment "
                       "holds {}, {}, {}, {}",
                       out.frame_count, out.joint_count, out.translated_count, out.marker_count,
                       shape.frame_count, shape.joint_count, shape.translated_count, shape.marker_count));
  auto ok = pack::decode_fragment_frames(payload, out, range);
  if (!ok) {
    Error e = std::move(ok.error());
    if (!e.where.empty()) e.message = e.where + ": " + e.message;
    e.where = fragment_where(index);
    return std::unexpected(std::move(e));
  }
  return {};
}

std::vector<VerifyIssue> PackReader::verify() const {
  std::vector<VerifyIssue> issues;
  const auto section = bytes_.subspan(fragments_offset_, fragments_size_);
  const std::uint64_t computed = hash(section);
  if (computed != fragments_checksum_)
    issues.push_back({ErrorCode::checksum, section_where(format::SectionId::fragments),
                      strfmt("checksum {} stored, {} computed", hex(fragments_checksum_), hex(computed))});
  const MaxShape m = max_fragment_shape();
  std::vector<glm::quat> rotations(m.rotations);
  std::vector<glm::vec3> translations(m.translations), markers(m.markers);
  std::vector<std::uint8_t> valid(m.markers);
  // The zero padding: in version 1 after each payload up to the next page; in version 2 before each
  // block extent and between the payloads of a block. Where a damaged record's payload would lie,
  // nothing is known and nothing is checked.
  auto zeros = [&](std::uint64_t from, std::uint64_t to, const std::string& where) {
    for (std::uint64_t b = from; b < to && b < bytes_.size(); ++b)
      if (bytes_[b] != std::byte{0}) {
        issues.push_back({ErrorCode::bad_value, where, strfmt("nonzero padding @byte {}", b)});
        return;
      }
  };
  if (version_ == format::kVersion1) {
    for (std::uint32_t i = 0; i < fragment_count_; ++i) {
      const FragmentInfo f = fragment(i);
      if (!f.damaged)
        zeros(f.offset + f.size, format::align_up(f.offset + f.size, page_size_), fragment_where(i));
    }
  } else {
    std::uint64_t prev_end = fragments_offset_;
    bool prev_sound = true;
    for (const BlockInfo blk : blocks()) {
      if (blk.damaged) {
        prev_sound = false;
        continue;
      }
      const std::string bw = strfmt("{} block {} of sequence {}", section_where(format::SectionId::fragments),
                                    blk.block, blk.sequence);
      if (prev_sound) zeros(prev_end, blk.offset, bw);
      const SequenceInfo& q = sequences_[blk.sequence];
      std::optional<FragmentInfo> prev;
      for (std::size_t p = 0; p < kBodyPartCount; ++p) {
        if (q.part_first[p] == format::kNoFragment) continue;
        const FragmentInfo f = fragment(q.part_first[p] + blk.block);
        if (prev && !prev->damaged && !f.damaged) zeros(prev->offset + prev->size, f.offset, bw);
        prev = f;
      }
      prev_end = blk.offset + blk.size;
      prev_sound = true;
    }
  }
  for (std::uint32_t i = 0; i < fragment_count_; ++i) {
    if (const FragmentDamage* d = fragment_damage(i)) {
      issues.push_back({d->error.code, d->error.where, d->error.message});
      continue;
    }
    FragmentView v = fragment_shape(i);
    v.rotations = std::span(rotations).first(std::size_t{v.frame_count} * v.joint_count);
    v.translations = std::span(translations).first(std::size_t{v.frame_count} * v.translated_count);
    v.markers = std::span(markers).first(std::size_t{v.frame_count} * v.marker_count);
    v.marker_valid = std::span(valid).first(std::size_t{v.frame_count} * v.marker_count);
    if (auto ok = decode_fragment(i, v); !ok)
      issues.push_back({ok.error().code, ok.error().where, ok.error().message});
  }
  return issues;
}

}  // namespace signcom::pack
