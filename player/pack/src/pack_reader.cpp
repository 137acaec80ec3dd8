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
#include <utility>

#include "signcom/core/strfmt.h"

namespace signcom::pack {

namespace {

using format::load;
using format::SectionId;

constexpr std::uint32_t kSupportedVersions[] = {format::kVersion};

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
    damage_ = std::move(other.damage_);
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
  using namespace format;
  bytes_ = bytes;
  const std::string where = source_.empty() ? "pack header" : source_ + ": pack header";
  if (bytes.size() < kHeaderFixedSize)
    return fail(ErrorCode::truncated, where,
                strfmt("file has {} bytes, a pack header needs at least {}", bytes.size(), kHeaderFixedSize));
  if (std::memcmp(bytes.data(), kMagic, 4) != 0)
    return fail(ErrorCode::bad_magic, where,
                strfmt("found magic {:02x} {:02x} {:02x} {:02x}, expected \"SCPK\"",
                       std::to_integer<unsigned>(bytes[0]), std::to_integer<unsigned>(bytes[1]),
                       std::to_integer<unsigned>(bytes[2]), std::to_integer<unsigned>(bytes[3])));
  version_ = load<std::uint32_t>(bytes, header::kVersionAt);
  if (std::ranges::find(kSupportedVersions, version_) == std::end(kSupportedVersions))
    return fail(ErrorCode::bad_version, where,
                strfmt("pack format version {}, this reader supports version {}", version_, versions_text()));
  page_size_ = load<std::uint32_t>(bytes, header::kPageSizeAt);
  if (page_size_ != kPageSize)
    return fail(ErrorCode::unsupported, where,
                strfmt("page size {}, this reader supports {}", page_size_, kPageSize));
  flags_ = load<std::uint32_t>(bytes, header::kFlagsAt);
  if (flags_ != 0)
    return fail(ErrorCode::unsupported, where, strfmt("flags {:#x}, version 1 defines none", flags_));
  const auto section_count = load<std::uint32_t>(bytes, header::kSectionCountAt);
  if (section_count != kSectionCount)
    return fail(ErrorCode::bad_value, where,
                strfmt("{} sections, version 1 has {}", section_count, kSectionCount));
  if (bytes.size() < kHeaderSize)
    return fail(ErrorCode::truncated, where,
                strfmt("file has {} bytes, the header and directory need {}", bytes.size(), kHeaderSize));
  std::array<std::byte, kHeaderSize> h;
  std::memcpy(h.data(), bytes.data(), kHeaderSize);
  std::memset(h.data() + header::kHeaderChecksumAt, 0, 8);
  const auto stored = load<std::uint64_t>(bytes, header::kHeaderChecksumAt);
  const std::uint64_t computed = hash(h);
  if (stored != computed)
    return fail(ErrorCode::checksum, where,
                strfmt("header checksum {} stored, {} computed", hex(stored), hex(computed)));
  if (load<std::uint32_t>(bytes, header::kReserved0At) != 0 ||
      load<std::uint64_t>(bytes, header::kReserved1At) != 0)
    return fail(ErrorCode::bad_value, where, "reserved header fields are not zero");
  const auto file_size = load<std::uint64_t>(bytes, header::kFileSizeAt);
  if (bytes.size() < file_size)
    return fail(ErrorCode::truncated, where,
                strfmt("file has {} bytes, the header says {}", bytes.size(), file_size));
  if (bytes.size() > file_size)
    return fail(ErrorCode::bad_value, where,
                strfmt("file has {} bytes, the header says {}: trailing bytes", bytes.size(), file_size));
  if (auto ok = parse_directory(); !ok) return ok;
  if (auto ok = parse_skeleton(bytes.subspan(sections_[1].offset, sections_[1].size)); !ok) return ok;
  return parse_sequences(bytes.subspan(sections_[3].offset, sections_[3].size));
}

Result<void> PackReader::parse_directory() {
  using namespace format;
  const std::uint64_t file_size = bytes_.size();
  std::uint64_t prev_end = kHeaderSize;
  sections_.clear();
  for (std::uint32_t i = 0; i < kSectionCount; ++i) {
    const std::size_t at = kHeaderFixedSize + i * kDirectoryEntrySize;
    const auto id = load<std::uint32_t>(bytes_, at + dir::kIdAt);
    const auto expected_id = static_cast<SectionId>(i + 1);
    const std::string where = section_where(expected_id);
    if (id != i + 1)
      return fail(ErrorCode::bad_value, where,
                  strfmt("directory entry {} has section id {}, expected {}", i, id, i + 1));
    if (load<std::uint32_t>(bytes_, at + dir::kReservedAt) != 0)
      return fail(ErrorCode::bad_value, where, "reserved directory field is not zero");
    SectionInfo s{expected_id, load<std::uint64_t>(bytes_, at + dir::kOffsetAt),
                  load<std::uint64_t>(bytes_, at + dir::kSizeAt),
                  load<std::uint64_t>(bytes_, at + dir::kChecksumAt)};
    const bool is_fragments = expected_id == SectionId::fragments;
    const std::uint64_t expected = align_up(prev_end, is_fragments ? page_size_ : kSectionAlignment);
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
  strings_ = bytes_.subspan(sections_[0].offset, sections_[0].size);
  index_ = bytes_.subspan(sections_[2].offset, sections_[2].size);
  face_ = bytes_.subspan(sections_[4].offset, sections_[4].size);
  fragments_offset_ = sections_[5].offset;
  fragments_size_ = sections_[5].size;
  fragments_checksum_ = sections_[5].checksum;
  return {};
}

namespace {

// Reads a StringRef at `at` of `s` from `strings`.
Result<std::string> string_at(std::span<const std::byte> s, std::size_t at,
                              std::span<const std::byte> strings, const std::string& where,
                              std::string_view what) {
  const auto off = load<std::uint32_t>(s, at);
  const auto len = load<std::uint32_t>(s, at + 4);
  if (!in_bounds(off, len, strings.size()))
    return fail(ErrorCode::out_of_bounds, where,
                strfmt("{} string [{}, +{}) lies outside the strings section ({} bytes) @byte {}", what, off,
                       len, strings.size(), at));
  return std::string(reinterpret_cast<const char*>(strings.data()) + off, len);
}

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

glm::vec3 load_vec3(std::span<const std::byte> s, std::size_t at) {
  return {load<float>(s, at), load<float>(s, at + 4), load<float>(s, at + 8)};
}

}  // namespace

Result<void> PackReader::parse_skeleton(std::span<const std::byte> s) {
  using namespace format;
  const std::string where = section_where(SectionId::skeleton);
  if (s.size() < kSkeletonHeaderSize)
    return fail(ErrorCode::truncated, where,
                strfmt("section has {} bytes, expected at least {}", s.size(), kSkeletonHeaderSize));
  const auto joints = load<std::uint32_t>(s, 0);
  const auto ends = load<std::uint32_t>(s, 4);
  if (joints == 0 || joints > kMaxJoints)
    return fail(ErrorCode::bad_value, where, strfmt("{} joints, expected 1 to {}", joints, kMaxJoints));
  const std::uint64_t expected = kSkeletonHeaderSize + std::uint64_t{joints} * kJointRecordSize +
                                 std::uint64_t{ends} * kEndSiteRecordSize;
  if (s.size() != expected)
    return fail(
        ErrorCode::bad_value, where,
        strfmt("section has {} bytes, {} joints and {} end sites need {}", s.size(), joints, ends, expected));
  auto unit = string_at(s, 8, strings_, where, "unit");
  if (!unit) return std::unexpected(unit.error());
  unit_ = std::move(*unit);
  Skeleton& k = skeleton_;
  k = Skeleton{};
  animated_translation_.assign(joints, 0);
  for (std::uint32_t j = 0; j < joints; ++j) {
    const std::size_t at = kSkeletonHeaderSize + std::size_t{j} * kJointRecordSize;
    auto name = string_at(s, at, strings_, where, "joint name");
    if (!name) return std::unexpected(name.error());
    const auto parent = load<std::int16_t>(s, at + 8);
    const auto part = load<std::uint8_t>(s, at + 10);
    const auto flags = load<std::uint8_t>(s, at + 11);
    const glm::vec3 offset = load_vec3(s, at + 12);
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
  for (std::uint32_t e = 0; e < ends; ++e) {
    const std::size_t at =
        kSkeletonHeaderSize + std::size_t{joints} * kJointRecordSize + std::size_t{e} * kEndSiteRecordSize;
    const auto parent = load<std::int16_t>(s, at);
    const glm::vec3 offset = load_vec3(s, at + 4);
    if (parent < 0 || static_cast<std::uint32_t>(parent) >= joints)
      return fail(ErrorCode::bad_value, where,
                  strfmt("end site {} has parent {}, expected 0 to {}", e, parent, joints - 1));
    if (load<std::uint16_t>(s, at + 2) != 0)
      return fail(ErrorCode::bad_value, where, strfmt("end site {}: reserved field is not zero", e));
    if (!finite(offset))
      return fail(ErrorCode::bad_value, where, strfmt("end site {} has a non-finite offset", e));
    k.end_sites.push_back({parent, offset});
  }
  assert(k.is_valid());
  for (auto& v : part_joints_) v.clear();
  for (auto& v : part_translated_) v.clear();
  for (std::uint32_t j = 0; j < joints; ++j) {
    const auto p = static_cast<std::size_t>(k.parts[j]);
    part_joints_[p].push_back(static_cast<std::uint16_t>(j));
    if (animated_translation_[j] != 0) part_translated_[p].push_back(static_cast<std::uint16_t>(j));
  }
  return {};
}

Result<void> PackReader::parse_sequences(std::span<const std::byte> s) {
  using namespace format;
  const std::string where = section_where(SectionId::sequences);
  if (s.size() < kSequencesHeaderSize)
    return fail(ErrorCode::truncated, where,
                strfmt("section has {} bytes, expected at least {}", s.size(), kSequencesHeaderSize));
  const auto seq_count = load<std::uint32_t>(s, 0);
  fragment_frames_ = load<std::uint32_t>(s, 4);
  const auto frag_count = load<std::uint32_t>(s, 8);
  const auto label_count = load<std::uint32_t>(s, 12);
  if (fragment_frames_ == 0 || fragment_frames_ > kMaxFragmentFrames)
    return fail(ErrorCode::bad_value, where,
                strfmt("fragment_frames is {}, expected 1 to {}", fragment_frames_, kMaxFragmentFrames));
  const std::uint64_t labels_at = kSequencesHeaderSize + std::uint64_t{seq_count} * kSequenceRecordSize;
  const std::uint64_t frags_at = labels_at + std::uint64_t{label_count} * kStringRefSize;
  const std::uint64_t expected = frags_at + std::uint64_t{frag_count} * kFragmentRecordSize;
  if (s.size() != expected)
    return fail(ErrorCode::bad_value, where,
                strfmt("section has {} bytes, {} sequences, {} marker labels and {} fragments need {}",
                       s.size(), seq_count, label_count, frag_count, expected));
  PartMask joint_parts = 0;
  std::size_t max_part_joints = 0;
  for (std::size_t p = 0; p < kBodyPartCount; ++p) {
    if (!part_joints_[p].empty()) joint_parts |= part_bit(static_cast<BodyPart>(p));
    max_part_joints = std::max(max_part_joints, part_joints_[p].size());
  }

  sequences_.clear();
  sequences_.reserve(seq_count);
  std::uint32_t next_label = 0;
  std::uint64_t next_fragment = 0;
  for (std::uint32_t i = 0; i < seq_count; ++i) {
    const std::size_t at = kSequencesHeaderSize + std::size_t{i} * kSequenceRecordSize;
    SequenceInfo q;
    auto name = string_at(s, at + seq::kNameAt, strings_, where, "sequence name");
    if (!name) return std::unexpected(name.error());
    q.name = std::move(*name);
    const std::string sw = strfmt("sequence {} '{}'", i, q.name);
    q.frame_count = load<std::uint32_t>(s, at + seq::kFrameCountAt);
    const auto markers = load<std::uint32_t>(s, at + seq::kMarkerCountAt);
    q.rate = load<double>(s, at + seq::kRateAt);
    const auto label_first = load<std::uint32_t>(s, at + seq::kMarkerLabelFirstAt);
    q.block_count = load<std::uint32_t>(s, at + seq::kBlockCountAt);
    if (q.frame_count == 0) return fail(ErrorCode::bad_value, where, sw + " has no frames");
    if (!std::isfinite(q.rate) || q.rate <= 0.0)
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} has rate {}, expected a positive number", sw, q.rate));
    if (markers > kMaxMarkers)
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} has {} markers, at most {}", sw, markers, kMaxMarkers));
    const std::uint64_t block_frames = std::min(fragment_frames_, q.frame_count);
    const std::uint64_t channels = std::max<std::uint64_t>(max_part_joints, markers);
    if (block_frames * channels > kMaxFragmentSamples)
      return fail(ErrorCode::bad_value, where,
                  strfmt("{}: fragments of {} frames x {} channels exceed {} samples", sw, block_frames,
                         channels, kMaxFragmentSamples));
    const std::uint32_t blocks = (q.frame_count - 1) / fragment_frames_ + 1;
    if (q.block_count != blocks)
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} has {} fragments per part, {} frames in blocks of {} need {}", sw, q.block_count,
                         q.frame_count, fragment_frames_, blocks));
    if (label_first != next_label || markers > label_count - next_label)
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} marker labels [{}, +{}), expected to start at {} within {} labels", sw,
                         label_first, markers, next_label, label_count));
    for (std::uint32_t m = 0; m < markers; ++m) {
      auto label = string_at(s, labels_at + std::size_t{label_first + m} * kStringRefSize, strings_, where,
                             "marker label");
      if (!label) return std::unexpected(label.error());
      q.marker_labels.push_back(std::move(*label));
    }
    next_label += markers;
    const PartMask parts = joint_parts | (markers > 0 ? part_bit(BodyPart::Face) : PartMask{0});
    q.parts = parts;
    for (std::size_t p = 0; p < kBodyPartCount; ++p) {
      const auto first = load<std::uint32_t>(s, at + seq::kPartFirstAt + 4 * p);
      const auto part = static_cast<BodyPart>(p);
      const bool present = (parts & part_bit(part)) != 0;
      if (!present && first != kNoFragment)
        return fail(ErrorCode::bad_value, where,
                    strfmt("{} part {} has fragment {}, expected none", sw, to_string(part), first));
      if (present && first != next_fragment)
        return fail(ErrorCode::bad_value, where,
                    strfmt("{} part {} starts at fragment {}, expected {}", sw, to_string(part), first,
                           next_fragment));
      if (present) {
        next_fragment += blocks;
        if (next_fragment > frag_count)
          return fail(ErrorCode::bad_value, where,
                      strfmt("{} part {} needs fragments up to {}, the table has {}", sw, to_string(part),
                             next_fragment, frag_count));
      }
      q.part_first[p] = first;
    }
    sequences_.push_back(std::move(q));
  }
  if (next_label != label_count || next_fragment != frag_count)
    return fail(ErrorCode::bad_value, where,
                strfmt("sequences use {} marker labels and {} fragments, the section has {} and {}",
                       next_label, next_fragment, label_count, frag_count));

  fragments_.clear();
  fragments_.reserve(frag_count);
  damage_.clear();
  // The payload locations. A record's part and frames are structure (the shapes readers size their
  // buffers from) and stay strict; its offset and size only say where one payload lies, so a wrong
  // one marks that fragment damaged and the rest of the pack stays usable. The expected layout is
  // sequential: each payload at the padded end of the previous one. After a damaged record the true
  // end of its payload is unknown, so the next record may start anywhere at or after the last
  // trusted end.
  const std::uint64_t section_at = sections_[3].offset;
  const std::uint64_t end = fragments_offset_ + fragments_size_;
  std::uint64_t next_offset = fragments_offset_;
  bool previous_sound = true;  // the record before (or the section start) fixes next_offset exactly
  for (std::uint32_t i = 0; i < seq_count; ++i) {
    const SequenceInfo& q = sequences_[i];
    for (std::size_t p = 0; p < kBodyPartCount; ++p) {
      if ((q.parts & part_bit(static_cast<BodyPart>(p))) == 0) continue;
      for (std::uint32_t b = 0; b < q.block_count; ++b) {
        const std::size_t index = fragments_.size();
        const std::size_t at = frags_at + index * kFragmentRecordSize;
        FragmentInfo f;
        f.offset = load<std::uint64_t>(s, at + frag::kOffsetAt);
        f.size = load<std::uint32_t>(s, at + frag::kSizeAt);
        f.first_frame = load<std::uint32_t>(s, at + frag::kFirstFrameAt);
        f.frame_count = load<std::uint32_t>(s, at + frag::kFrameCountAt);
        const auto part = load<std::uint8_t>(s, at + frag::kPartAt);
        f.part = static_cast<BodyPart>(p);
        f.sequence = i;
        f.checksum = load<std::uint64_t>(s, at + frag::kChecksumAt);
        const bool reserved_zero = load<std::uint8_t>(s, at + frag::kReservedAt) == 0 &&
                                   load<std::uint16_t>(s, at + frag::kReservedAt + 1) == 0;
        const std::uint32_t first_frame = b * fragment_frames_;
        const std::uint32_t frames = std::min(fragment_frames_, q.frame_count - first_frame);
        fragments_.push_back(f);
        const auto fi = static_cast<std::uint32_t>(index);
        const std::string fw = (source_.empty() ? "" : source_ + ": ") + fragment_where(fi);
        if (part != p || !reserved_zero)
          return fail(ErrorCode::bad_value, fw,
                      strfmt("record says part {} (reserved bytes {}), expected part {}", part,
                             reserved_zero ? "zero" : "not zero", p));
        if (f.first_frame != first_frame || f.frame_count != frames)
          return fail(ErrorCode::bad_value, fw,
                      strfmt("frames [{}, +{}), expected [{}, +{})", f.first_frame, f.frame_count,
                             first_frame, frames));
        const std::uint64_t record_at = section_at + at;
        if (f.size == 0) {
          mark_damaged(fi, record_at, ErrorCode::bad_value, "has an empty payload (size 0)");
        } else if (f.offset % page_size_ != 0) {
          mark_damaged(fi, record_at, ErrorCode::bad_value,
                       strfmt("is misaligned (offset {} is not a multiple of the page size {})", f.offset,
                              page_size_));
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
          mark_damaged(fi - 1, record_at - kFragmentRecordSize, ErrorCode::bad_value,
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
    }
  }
  if (previous_sound && next_offset != end && !fragments_.empty()) {
    // The last record is sound by itself but its padded end is not the end of the file: the record
    // is wrong when its payload fails its checksum, otherwise the section is.
    const auto last = static_cast<std::uint32_t>(fragments_.size() - 1);
    const FragmentInfo& f = fragments_[last];
    if (hash(bytes_.subspan(f.offset, f.size)) != f.checksum) {
      mark_damaged(last, section_at + frags_at + std::uint64_t{last} * kFragmentRecordSize, ErrorCode::bad_value,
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

void PackReader::mark_damaged(std::uint32_t index, std::uint64_t record_at, ErrorCode code, std::string what) {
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

const FragmentDamage* PackReader::fragment_damage(std::uint32_t index) const {
  if (index >= fragments_.size() || !fragments_[index].damaged) return nullptr;
  const auto it = std::ranges::lower_bound(damage_, index, {}, &FragmentDamage::index);
  return it != damage_.end() && it->index == index ? &*it : nullptr;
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

std::span<const FragmentInfo> PackReader::fragments(std::uint32_t sequence, BodyPart part) const {
  const auto p = static_cast<std::size_t>(part);
  if (sequence >= sequences_.size() || p >= kBodyPartCount) return {};
  const SequenceInfo& q = sequences_[sequence];
  if (q.part_first[p] == format::kNoFragment) return {};
  return std::span<const FragmentInfo>(fragments_).subspan(q.part_first[p], q.block_count);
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
  assert(index < fragments_.size());
  const FragmentInfo& f = fragments_[index];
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
  MaxShape m;
  for (std::uint32_t i = 0; i < fragments_.size(); ++i) {
    const FragmentView v = fragment_shape(i);
    m.rotations = std::max(m.rotations, std::size_t{v.frame_count} * v.joint_count);
    m.translations = std::max(m.translations, std::size_t{v.frame_count} * v.translated_count);
    m.markers = std::max(m.markers, std::size_t{v.frame_count} * v.marker_count);
    if (!fragments_[i].damaged) m.payload_bytes = std::max<std::size_t>(m.payload_bytes, fragments_[i].size);
  }
  return m;
}

std::string PackReader::fragment_where(std::uint32_t index) const {
  if (index >= fragments_.size()) return strfmt("fragment #{}", index);
  return strfmt("{} @byte {}", fragment_label(index), fragments_[index].offset);
}

std::string PackReader::fragment_label(std::uint32_t index) const {
  if (index >= fragments_.size()) return strfmt("fragment #{}", index);
  const FragmentInfo& f = fragments_[index];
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
  if (index >= fragments_.size())
    return fail(ErrorCode::not_found, section_where(format::SectionId::sequences),
                strfmt("no fragment {} ({} fragments)", index, fragments_.size()));
  if (const FragmentDamage* d = fragment_damage(index)) return std::unexpected(d->error);
  const FragmentInfo& f = fragments_[index];
  if (!in_bounds(f.offset, f.size, bytes_.size()))
    return fail(ErrorCode::out_of_bounds, fragment_where(index), "payload ends past the end of the file");
  const auto payload = bytes_.subspan(f.offset, f.size);
  if (auto ok = check_payload(index, payload); !ok) return std::unexpected(std::move(ok.error()));
  return payload;
}

Result<void> PackReader::check_payload(std::uint32_t index, std::span<const std::byte> payload) const {
  if (index >= fragments_.size())
    return fail(ErrorCode::not_found, section_where(format::SectionId::sequences),
                strfmt("no fragment {} ({} fragments)", index, fragments_.size()));
  if (const FragmentDamage* d = fragment_damage(index)) return std::unexpected(d->error);
  const FragmentInfo& f = fragments_[index];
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
  if (auto ok = check_payload(index, payload); !ok) return ok;
  const FragmentView shape = fragment_shape(index);
  if (out.frame_count != shape.frame_count || out.joint_count != shape.joint_count ||
      out.translated_count != shape.translated_count || out.marker_count != shape.marker_count)
    return fail(ErrorCode::mismatch, fragment_where(index),
                strfmt("caller expects {} frames, {} joints, {} translated, {} markers; the fragment "
                       "holds {}, {}, {}, {}",
                       out.frame_count, out.joint_count, out.translated_count, out.marker_count,
                       shape.frame_count, shape.joint_count, shape.translated_count, shape.marker_count));
  auto ok = pack::decode_fragment(payload, out);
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
  for (std::uint32_t i = 0; i < fragments_.size(); ++i) {
    const FragmentInfo& f = fragments_[i];
    if (const FragmentDamage* d = fragment_damage(i)) {
      issues.push_back({d->error.code, d->error.where, d->error.message});
      continue;
    }
    const std::uint64_t pad_end =
        std::min<std::uint64_t>(format::align_up(f.offset + f.size, page_size_), bytes_.size());
    for (std::uint64_t b = f.offset + f.size; b < pad_end; ++b) {
      if (bytes_[b] != std::byte{0}) {
        issues.push_back({ErrorCode::bad_value, fragment_where(i),
                          strfmt("nonzero padding after the payload @byte {}", b)});
        break;
      }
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
