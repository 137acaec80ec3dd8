#include "signcom/packer/pack_writer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>
#include <unordered_map>

#include "signcom/core/strfmt.h"
#include "signcom/pack/pack_format.h"

namespace signcom::packer {

namespace {

namespace fmt = signcom::pack::format;
using fmt::align_up;

// Where the bytes go: memory (build_pack_bytes) or the temporary file (write_pack). Bytes never
// written read as zero.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual Result<void> write_at(std::uint64_t offset, std::span<const std::byte> bytes) = 0;
  // Sets the final size (extending with zeros).
  virtual Result<void> finish(std::uint64_t size) = 0;
};

class MemorySink final : public Sink {
 public:
  Result<void> write_at(std::uint64_t offset, std::span<const std::byte> bytes) override {
    // An empty section (the face section of a pack without markers) has no data pointer, and
    // memcpy from a null pointer is undefined even for 0 bytes (UBSan, test_streamer).
    if (bytes.empty()) return {};
    if (offset + bytes.size() > data.size()) data.resize(offset + bytes.size());
    std::memcpy(data.data() + offset, bytes.data(), bytes.size());
    return {};
  }
  Result<void> finish(std::uint64_t size) override {
    data.resize(size);
    return {};
  }
  std::vector<std::byte> data;
};

class FileSink final : public Sink {
 public:
  FileSink(int fd, std::string where) : fd_(fd), where_(std::move(where)) {}
  Result<void> write_at(std::uint64_t offset, std::span<const std::byte> bytes) override {
    while (!bytes.empty()) {
      const ssize_t n = ::pwrite(fd_, bytes.data(), bytes.size(), static_cast<off_t>(offset));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        return fail(ErrorCode::io, where_,
                    strfmt("cannot write {} bytes at byte {}: {}", bytes.size(), offset,
                           n < 0 ? std::strerror(errno) : "nothing written"));
      bytes = bytes.subspan(static_cast<std::size_t>(n));
      offset += static_cast<std::uint64_t>(n);
    }
    return {};
  }
  Result<void> finish(std::uint64_t size) override {
    if (::ftruncate(fd_, static_cast<off_t>(size)) != 0)
      return fail(ErrorCode::io, where_, strfmt("cannot set the size to {}: {}", size, std::strerror(errno)));
    return {};
  }

 private:
  int fd_;
  std::string where_;
};

// The strings section: each distinct string stored once.
class StringTable {
 public:
  fmt::StringRef add(const std::string& s) {
    auto it = offsets_.find(s);
    if (it == offsets_.end()) {
      it = offsets_.emplace(s, static_cast<std::uint32_t>(bytes.size())).first;
      const auto* p = reinterpret_cast<const std::byte*>(s.data());
      bytes.insert(bytes.end(), p, p + s.size());
    }
    return {it->second, static_cast<std::uint32_t>(s.size())};
  }
  std::vector<std::byte> bytes;

 private:
  std::unordered_map<std::string, std::uint32_t> offsets_;
};

std::string seq_where(std::size_t i, const SequenceInput& s) {
  return strfmt("pack input sequence {} '{}'", i, s.name);
}

PartMask joint_parts(const Skeleton& k) {
  PartMask m = 0;
  for (BodyPart p : k.parts) m |= part_bit(p);
  return m;
}

std::size_t marker_count(const SequenceInput& s) {
  return s.face != nullptr ? s.face->marker_count() : 0;
}

Result<void> validate(const PackInput& in) {
  const Skeleton& k = in.skeleton;
  const std::string where = "pack input skeleton";
  if (!k.is_valid())
    return fail(ErrorCode::bad_value, where, "arrays disagree in size or parents are not ordered");
  if (k.joint_count() == 0 || k.joint_count() > fmt::kMaxJoints)
    return fail(ErrorCode::bad_value, where,
                strfmt("{} joints, expected 1 to {}", k.joint_count(), fmt::kMaxJoints));
  for (std::size_t j = 0; j < k.joint_count(); ++j)
    if (static_cast<int>(k.parts[j]) >= static_cast<int>(BodyPart::Face))
      return fail(ErrorCode::bad_value, where,
                  strfmt("joint {} '{}' has part {}, expected a leaf part with joints", j, k.names[j],
                         static_cast<int>(k.parts[j])));
  if (in.format_version != fmt::kVersion1 && in.format_version != fmt::kVersion2)
    return fail(ErrorCode::unsupported, "pack input",
                strfmt("format version {}, this writer writes {} and {}", in.format_version, fmt::kVersion1,
                       fmt::kVersion2));
  if (in.fragment_frames == 0 || in.fragment_frames > fmt::kMaxFragmentFrames)
    return fail(
        ErrorCode::bad_value, "pack input",
        strfmt("fragment_frames is {}, expected 1 to {}", in.fragment_frames, fmt::kMaxFragmentFrames));
  std::array<std::size_t, kBodyPartCount> part_sizes{};
  for (BodyPart p : k.parts) ++part_sizes[static_cast<std::size_t>(p)];
  const std::size_t max_part_joints = *std::max_element(part_sizes.begin(), part_sizes.end());
  const std::vector<std::uint8_t>* animated = nullptr;
  for (std::size_t i = 0; i < in.sequences.size(); ++i) {
    const SequenceInput& s = in.sequences[i];
    const std::string w = seq_where(i, s);
    if (s.name.empty()) return fail(ErrorCode::bad_value, w, "the sequence has no name");
    for (std::size_t o = 0; o < i; ++o)
      if (in.sequences[o].name == s.name)
        return fail(ErrorCode::bad_value, w, strfmt("the name is also sequence {}'s", o));
    if (s.motion == nullptr) return fail(ErrorCode::bad_value, w, "no motion");
    const Motion& m = *s.motion;
    if (m.skeleton.names != k.names || m.skeleton.parents != k.parents)
      return fail(ErrorCode::mismatch, w, "the motion's skeleton differs from the pack's (names or parents)");
    const std::size_t n = std::size_t{m.frame_count} * k.joint_count();
    if (m.frame_count == 0) return fail(ErrorCode::bad_value, w, "the motion has no frames");
    if (m.rotations.size() != n || m.translations.size() != n ||
        m.animated_translation.size() != k.joint_count())
      return fail(ErrorCode::mismatch, w,
                  strfmt("{} rotations, {} translations, {} animated flags; {} frames of {} joints need {}, "
                         "{}, {}",
                         m.rotations.size(), m.translations.size(), m.animated_translation.size(),
                         m.frame_count, k.joint_count(), n, n, k.joint_count()));
    if (!std::isfinite(m.frame_time) || m.frame_time <= 0.0)
      return fail(ErrorCode::bad_value, w, strfmt("frame time {}, expected a positive number", m.frame_time));
    if (animated != nullptr && *animated != m.animated_translation)
      return fail(ErrorCode::mismatch, w, "animated translations differ from the first sequence's");
    animated = &m.animated_translation;
    const std::uint64_t block_frames = std::min(in.fragment_frames, m.frame_count);
    const std::uint64_t channels = std::max(max_part_joints, marker_count(s));
    if (block_frames * channels > fmt::kMaxFragmentSamples)
      return fail(ErrorCode::unsupported, w,
                  strfmt("fragments of {} frames x {} channels exceed {} samples: lower fragment_frames",
                         block_frames, channels, fmt::kMaxFragmentSamples));
    if (s.face != nullptr) {
      const MarkerSet& f = *s.face;
      if (f.marker_count() > fmt::kMaxMarkers)
        return fail(ErrorCode::bad_value, w,
                    strfmt("{} face markers, at most {}", f.marker_count(), fmt::kMaxMarkers));
      if (f.frame_count != m.frame_count)
        return fail(ErrorCode::mismatch, w,
                    strfmt("face markers have {} frames, the motion {}", f.frame_count, m.frame_count));
      const double rate = 1.0 / m.frame_time;
      if (!(std::abs(f.rate - rate) <= 1e-6 * rate))
        return fail(ErrorCode::mismatch, w,
                    strfmt("face markers at {} Hz, the motion at {} Hz", f.rate, rate));
      const std::size_t fm = std::size_t{f.frame_count} * f.marker_count();
      if (f.positions.size() != fm || f.valid.size() != fm)
        return fail(ErrorCode::mismatch, w,
                    strfmt("{} marker positions and {} valid flags, {} frames of {} markers need {}",
                           f.positions.size(), f.valid.size(), f.frame_count, f.marker_count(), fm));
    }
  }
  return {};
}

// Copies one fragment's source out of the motion into reused buffers.
struct SourceBuffers {
  std::vector<float> precision;
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations, markers;
  std::vector<std::uint8_t> valid;
};

FragmentSource gather(const SequenceInput& s, BodyPart part, std::span<const std::uint16_t> joints,
                      std::span<const std::uint16_t> translated, std::span<const float> precision,
                      std::uint32_t first, std::uint32_t frames, SourceBuffers& b) {
  FragmentSource src;
  src.frame_count = frames;
  b.rotations.clear();
  b.translations.clear();
  b.markers.clear();
  b.valid.clear();
  if (part == BodyPart::Face) {
    const MarkerSet& f = *s.face;
    const std::size_t mc = f.marker_count();
    src.marker_count = static_cast<std::uint16_t>(mc);
    b.markers.assign(f.positions.begin() + static_cast<std::ptrdiff_t>(first * mc),
                     f.positions.begin() + static_cast<std::ptrdiff_t>((first + frames) * mc));
    b.valid.assign(f.valid.begin() + static_cast<std::ptrdiff_t>(first * mc),
                   f.valid.begin() + static_cast<std::ptrdiff_t>((first + frames) * mc));
  } else {
    const Motion& m = *s.motion;
    src.joint_count = static_cast<std::uint16_t>(joints.size());
    src.translated_count = static_cast<std::uint16_t>(translated.size());
    b.precision.clear();
    for (std::uint16_t j : joints) b.precision.push_back(precision[j]);
    src.rotation_precision = b.precision;
    for (std::uint32_t f = first; f < first + frames; ++f) {
      const auto r = m.frame_rotations(f);
      const auto t = m.frame_translations(f);
      for (std::uint16_t j : joints) b.rotations.push_back(r[j]);
      for (std::uint16_t j : translated) b.translations.push_back(t[j]);
    }
  }
  src.rotations = b.rotations;
  src.translations = b.translations;
  src.markers = b.markers;
  src.marker_valid = b.valid;
  return src;
}

struct XxhState {
  XxhState() : s(XXH3_createState()) { XXH3_64bits_reset(s); }
  ~XxhState() { XXH3_freeState(s); }
  XxhState(const XxhState&) = delete;
  XxhState& operator=(const XxhState&) = delete;
  XXH3_state_t* s;
};

std::uint64_t hash(std::span<const std::byte> b) {
  return XXH3_64bits(b.data(), b.size());
}

// Everything the writer knows before it writes a byte: the part layouts, the strings, the counts
// and where every section lies (every metadata size depends only on counts).
struct Plan {
  std::vector<std::uint8_t> animated;  // per joint, the flag all sequences share
  // Part layouts: the part's joints in index order and those with animated translation.
  std::array<std::vector<std::uint16_t>, kBodyPartCount> part_joints, part_translated;
  PartMask joint_parts = 0;
  // Each joint's rotations are quantised in proportion to its lever (its effect on model space).
  std::vector<float> precision;
  StringTable strings;
  fmt::StringRef unit_ref;
  std::vector<fmt::StringRef> joint_refs, seq_refs, label_refs;
  fmt::SkeletonLayout skeleton;
  fmt::SequencesLayout sequences;  // block_count 0 in version 1
  fmt::PerSection<std::uint64_t> offset, size, checksum;
};

PartMask sequence_parts(const Plan& plan, const SequenceInput& s) {
  return plan.joint_parts | (marker_count(s) > 0 ? part_bit(BodyPart::Face) : PartMask{0});
}

// The strings and the counts, and the stats that follow from the input alone.
Result<void> count_pack(const PackInput& in, Plan& plan, PackStats& st) {
  const Skeleton& k = in.skeleton;
  plan.unit_ref = plan.strings.add(in.unit);
  for (const std::string& n : k.names) plan.joint_refs.push_back(plan.strings.add(n));
  std::uint64_t fragment_count = 0, block_count = 0;
  for (const SequenceInput& s : in.sequences) {
    plan.seq_refs.push_back(plan.strings.add(s.name));
    if (s.face != nullptr)
      for (const std::string& l : s.face->labels) plan.label_refs.push_back(plan.strings.add(l));
    const std::uint64_t blocks = (s.motion->frame_count - 1) / in.fragment_frames + 1;
    fragment_count += blocks * static_cast<std::uint64_t>(std::popcount(sequence_parts(plan, s)));
    block_count += blocks;
    st.frames += s.motion->frame_count;
    st.raw_motion_bytes += std::uint64_t{s.motion->frame_count} * (12 + 16 * k.joint_count());
    st.raw_face_bytes += std::uint64_t{s.motion->frame_count} * 12 * marker_count(s);
  }
  if (fragment_count > 0xFFFFFFFEu || plan.label_refs.size() > 0xFFFFFFFFu ||
      plan.strings.bytes.size() > 0xFFFFFFFFu)
    return fail(ErrorCode::unsupported, "pack input",
                "more fragments, labels or string bytes than 32 bits count");
  st.raw_bytes = st.raw_motion_bytes + st.raw_face_bytes;
  st.sequences = in.sequences.size();
  st.fragments = fragment_count;
  plan.sequences = {in.sequences.size(), plan.label_refs.size(), fragment_count,
                    in.format_version == fmt::kVersion1 ? 0 : block_count};
  return {};
}

Result<Plan> plan_pack(const PackInput& in, PackStats& st) {
  using fmt::SectionId;
  const Skeleton& k = in.skeleton;
  Plan plan;
  plan.animated = in.sequences.empty() ? std::vector<std::uint8_t>(k.joint_count(), 0)
                                       : in.sequences[0].motion->animated_translation;
  for (std::size_t j = 0; j < k.joint_count(); ++j) {
    const auto p = static_cast<std::size_t>(k.parts[j]);
    plan.part_joints[p].push_back(static_cast<std::uint16_t>(j));
    if (plan.animated[j] != 0) plan.part_translated[p].push_back(static_cast<std::uint16_t>(j));
  }
  plan.joint_parts = joint_parts(k);
  plan.precision = rotation_precision_from_skeleton(k);
  if (auto ok = count_pack(in, plan, st); !ok) return std::unexpected(std::move(ok.error()));
  plan.skeleton = {k.joint_count(), k.end_sites.size()};
  plan.size[SectionId::strings] = plan.strings.bytes.size();
  plan.size[SectionId::skeleton] = plan.skeleton.size();
  plan.size[SectionId::index] = in.index_section.size();
  plan.size[SectionId::sequences] = plan.sequences.size();
  plan.size[SectionId::face] = in.face_section.size();
  std::uint64_t end = fmt::kHeaderSize;
  for (const SectionId id : fmt::kSectionOrder) {
    plan.offset[id] = fmt::section_start(id, end, in.format_version);
    end = plan.offset[id] + plan.size[id];
  }
  st.metadata_bytes = plan.offset[SectionId::fragments];
  return plan;
}

// The sequences section's header and marker-label refs (the records are stored as the fragments
// are written).
std::vector<std::byte> sequences_section(const PackInput& in, const Plan& plan) {
  using H = fmt::SequencesHeaderLayout;
  std::vector<std::byte> seqs(plan.size[fmt::SectionId::sequences]);
  fmt::put(seqs, 0, H::sequence_count, static_cast<std::uint32_t>(plan.sequences.sequence_count));
  fmt::put(seqs, 0, H::fragment_frames, in.fragment_frames);
  fmt::put(seqs, 0, H::fragment_count, static_cast<std::uint32_t>(plan.sequences.fragment_count));
  fmt::put(seqs, 0, H::marker_label_count, static_cast<std::uint32_t>(plan.sequences.marker_label_count));
  for (std::size_t i = 0; i < plan.label_refs.size(); ++i)
    fmt::store_ref(seqs, plan.sequences.label_at(i), plan.label_refs[i]);
  return seqs;
}

// Writes the fragments section (payloads and padding) through the sink, and stores the fragment,
// sequence and block records into the sequences section. Fragment records are in table order
// (sequence, part ascending, block); payloads are in that order in version 1 (each on its own page)
// and block by block in version 2 (the parts of a block back to back in one extent placed by
// format::place_extent).
class FragmentWriter {
 public:
  FragmentWriter(const PackInput& in, const Plan& plan, Sink& sink, std::vector<std::byte>& seqs,
                 PackStats& st, const ProgressFn& progress)
      : in_(in),
        plan_(plan),
        sink_(sink),
        seqs_(seqs),
        st_(st),
        progress_(progress),
        at_(plan.offset[fmt::SectionId::fragments]) {}

  // Writes every sequence's fragments; returns the end of the fragments section.
  Result<std::uint64_t> write_all() {
    for (std::size_t i = 0; i < in_.sequences.size(); ++i) {
      const auto part_first = store_sequence_record(i);
      const auto ok =
          in_.format_version == fmt::kVersion1 ? write_v1(i, part_first) : write_v2(i, part_first);
      if (!ok) return std::unexpected(std::move(ok.error()));
    }
    return at_;
  }
  std::uint64_t checksum() const { return XXH3_64bits_digest(hash_.s); }

 private:
  using PartFirst = std::array<std::uint32_t, kBodyPartCount>;
  static constexpr std::array<std::byte, fmt::kPageSize> kZeros{};

  std::uint32_t frames(std::size_t i) const { return in_.sequences[i].motion->frame_count; }
  std::uint32_t blocks(std::size_t i) const { return (frames(i) - 1) / in_.fragment_frames + 1; }
  std::uint32_t block_frames(std::size_t i, std::uint32_t b) const {
    return std::min(in_.fragment_frames, frames(i) - b * in_.fragment_frames);
  }

  // Stores sequence `i`'s record; returns the first fragment of each part (or kNoFragment).
  PartFirst store_sequence_record(std::size_t i) {
    using R = fmt::SequenceRecordLayout;
    const SequenceInput& s = in_.sequences[i];
    const std::size_t rec = plan_.sequences.sequence_at(i);
    const auto markers = static_cast<std::uint32_t>(marker_count(s));
    fmt::put(seqs_, rec, R::name, plan_.seq_refs[i]);
    fmt::put(seqs_, rec, R::frame_count, frames(i));
    fmt::put(seqs_, rec, R::marker_count, markers);
    fmt::put(seqs_, rec, R::rate, 1.0 / s.motion->frame_time);
    fmt::put(seqs_, rec, R::marker_label_first, label_first_);
    fmt::put(seqs_, rec, R::block_count, blocks(i));
    label_first_ += markers;
    const PartMask parts = sequence_parts(plan_, s);
    PartFirst part_first{};
    for (std::size_t p = 0; p < kBodyPartCount; ++p) {
      const bool present = (parts & part_bit(static_cast<BodyPart>(p))) != 0;
      part_first[p] = present ? fragment_ : fmt::kNoFragment;
      if (present) fragment_ += blocks(i);
      fmt::put(seqs_, rec, R::part_first, part_first[p], p);
    }
    return part_first;
  }

  // Version 1: part by part, block by block, each payload on its own page.
  Result<void> write_v1(std::size_t i, const PartFirst& part_first) {
    for (std::size_t p = 0; p < kBodyPartCount; ++p) {
      if (part_first[p] == fmt::kNoFragment) continue;
      const auto part = static_cast<BodyPart>(p);
      for (std::uint32_t b = 0; b < blocks(i); ++b) {
        auto payload = encode(i, part, b);
        if (!payload) return std::unexpected(std::move(payload.error()));
        if (auto ok = place(part_first[p] + b, *payload, part, b, i); !ok) return ok;
        if (auto ok = pad_to(align_up(at_, fmt::kPageSize)); !ok) return ok;
      }
    }
    return {};
  }

  // Version 2: block by block, the parts of a block in one extent.
  Result<void> write_v2(std::size_t i, const PartFirst& part_first) {
    for (std::uint32_t b = 0; b < blocks(i); ++b, ++block_first_) {
      std::uint64_t extent = 0;
      for (std::size_t p = 0; p < kBodyPartCount; ++p) {
        block_payloads_[p].clear();
        if (part_first[p] == fmt::kNoFragment) continue;
        auto payload = encode(i, static_cast<BodyPart>(p), b);
        if (!payload) return std::unexpected(std::move(payload.error()));
        block_payloads_[p] = std::move(*payload);
        extent = align_up(extent, fmt::kPayloadAlignment) + block_payloads_[p].size();
      }
      if (extent > 0xFFFFFFFFu)
        return fail(ErrorCode::unsupported, seq_where(i, in_.sequences[i]),
                    strfmt("block {} holds {} bytes, more than 32 bits count", b, extent));
      const std::uint64_t start = fmt::place_extent(at_, extent, fmt::kPageSize);
      if (auto ok = pad_to(start); !ok) return ok;
      const std::size_t br = plan_.sequences.block_at(block_first_);
      fmt::put(seqs_, br, fmt::BlockRecordLayout::offset, start);
      fmt::put(seqs_, br, fmt::BlockRecordLayout::size, static_cast<std::uint32_t>(extent));
      for (std::size_t p = 0; p < kBodyPartCount; ++p) {
        if (part_first[p] == fmt::kNoFragment) continue;
        if (auto ok = pad_to(align_up(at_, fmt::kPayloadAlignment)); !ok) return ok;
        if (auto ok = place(part_first[p] + b, block_payloads_[p], static_cast<BodyPart>(p), b, i); !ok)
          return ok;
      }
      assert(at_ == start + extent);
    }
    return {};
  }

  // Zeros of the fragments section from at_ up to `to`.
  Result<void> pad_to(std::uint64_t to) {
    assert(to >= at_ && to - at_ <= kZeros.size());
    const auto zeros = std::span(kZeros).first(static_cast<std::size_t>(to - at_));
    if (auto ok = sink_.write_at(at_, zeros); !ok) return ok;
    XXH3_64bits_update(hash_.s, zeros.data(), zeros.size());
    st_.padding_bytes += zeros.size();
    at_ = to;
    return {};
  }

  // The payload of block `b` of part `part` of sequence `i`.
  Result<std::vector<std::byte>> encode(std::size_t i, BodyPart part, std::uint32_t b) {
    const SequenceInput& s = in_.sequences[i];
    const auto p = static_cast<std::size_t>(part);
    const FragmentSource src = gather(s, part, plan_.part_joints[p], plan_.part_translated[p],
                                      plan_.precision, b * in_.fragment_frames, block_frames(i, b), buffers_);
    const std::string fw = strfmt("{}: fragment part {} #{}", seq_where(i, s), to_string(part), b);
    auto payload = encode_fragment(src, in_.codec);
    if (!payload) {
      Error e = std::move(payload.error());
      e.message = (e.where.empty() ? "" : e.where + ": ") + e.message;
      e.where = fw;
      return std::unexpected(std::move(e));
    }
    if (payload->empty() || payload->size() > 0xFFFFFFFFu)
      return fail(ErrorCode::bad_value, fw, strfmt("the encoder gave {} bytes", payload->size()));
    return payload;
  }

  // Writes `payload` at at_ and its record (table index `index`, block `b` of sequence `i`).
  Result<void> place(std::uint32_t index, std::span<const std::byte> payload, BodyPart part, std::uint32_t b,
                     std::size_t i) {
    using R = fmt::FragmentRecordLayout;
    if (auto ok = sink_.write_at(at_, payload); !ok) return ok;
    XXH3_64bits_update(hash_.s, payload.data(), payload.size());
    const std::size_t fr = plan_.sequences.fragment_at(index);
    fmt::put(seqs_, fr, R::offset, at_);
    fmt::put(seqs_, fr, R::size, static_cast<std::uint32_t>(payload.size()));
    fmt::put(seqs_, fr, R::first_frame, b * in_.fragment_frames);
    fmt::put(seqs_, fr, R::frame_count, block_frames(i, b));
    fmt::put(seqs_, fr, R::part, static_cast<std::uint8_t>(part));
    fmt::put(seqs_, fr, R::checksum, hash(payload));
    st_.packed_bytes += payload.size();
    if (part == BodyPart::Face) st_.packed_face_bytes += payload.size();
    at_ += payload.size();
    ++done_;
    if (progress_ && !progress_(PackProgress{done_, plan_.sequences.fragment_count, i}))
      return fail(ErrorCode::io, "pack output", "cancelled by the progress callback");
    return {};
  }

  const PackInput& in_;
  const Plan& plan_;
  Sink& sink_;
  std::vector<std::byte>& seqs_;
  PackStats& st_;
  const ProgressFn& progress_;
  XxhState hash_;
  SourceBuffers buffers_;
  std::array<std::vector<std::byte>, kBodyPartCount> block_payloads_;
  std::uint64_t at_;
  std::uint32_t fragment_ = 0, label_first_ = 0, block_first_ = 0;
  std::size_t done_ = 0;
};

std::vector<std::byte> skeleton_section(const Skeleton& k, const Plan& plan) {
  using J = fmt::JointRecordLayout;
  using E = fmt::EndSiteRecordLayout;
  using H = fmt::SkeletonHeaderLayout;
  std::vector<std::byte> skel(plan.size[fmt::SectionId::skeleton]);
  fmt::put(skel, 0, H::joint_count, static_cast<std::uint32_t>(k.joint_count()));
  fmt::put(skel, 0, H::end_site_count, static_cast<std::uint32_t>(k.end_sites.size()));
  fmt::put(skel, 0, H::unit, plan.unit_ref);
  for (std::size_t j = 0; j < k.joint_count(); ++j) {
    const std::size_t r = plan.skeleton.joint_at(j);
    fmt::put(skel, r, J::name, plan.joint_refs[j]);
    fmt::put(skel, r, J::parent, k.parents[j]);
    fmt::put(skel, r, J::part, static_cast<std::uint8_t>(k.parts[j]));
    fmt::put(skel, r, J::flags, plan.animated[j] != 0 ? fmt::kJointAnimatedTranslation : std::uint8_t{0});
    for (std::size_t c = 0; c < 3; ++c)
      fmt::put(skel, r, J::bind_offset, k.offsets[j][static_cast<int>(c)], c);
  }
  for (std::size_t e = 0; e < k.end_sites.size(); ++e) {
    const std::size_t r = plan.skeleton.end_site_at(e);
    fmt::put(skel, r, E::parent, k.end_sites[e].parent);
    for (std::size_t c = 0; c < 3; ++c)
      fmt::put(skel, r, E::offset, k.end_sites[e].offset[static_cast<int>(c)], c);
  }
  return skel;
}

// The header and the section directory, with the header checksum.
std::array<std::byte, fmt::kHeaderSize> header(std::uint32_t version, const Plan& plan,
                                               std::uint64_t file_size) {
  using H = fmt::HeaderLayout;
  using D = fmt::DirectoryEntryLayout;
  std::array<std::byte, fmt::kHeaderSize> h{};
  std::memcpy(h.data() + H::magic.at, fmt::kMagic, H::magic.width);
  fmt::put(h, 0, H::version, version);
  fmt::put(h, 0, H::page_size, fmt::kPageSize);
  fmt::put(h, 0, H::flags, 0);
  fmt::put(h, 0, H::file_size, file_size);
  fmt::put(h, 0, H::section_count, fmt::kSectionCount);
  for (const fmt::SectionId id : fmt::kSectionOrder) {
    const std::size_t d = fmt::directory_entry_at(id);
    fmt::put(h, d, D::id, static_cast<std::uint32_t>(id));
    fmt::put(h, d, D::offset, plan.offset[id]);
    fmt::put(h, d, D::size, plan.size[id]);
    fmt::put(h, d, D::checksum, plan.checksum[id]);
  }
  fmt::put(h, 0, H::checksum, hash(h));
  return h;
}

// Fragments first (the fragments section's start is known from the counts), then the metadata
// sections, then the header.
Result<PackStats> write_to(const PackInput& in, Sink& sink, const ProgressFn& progress) {
  using fmt::SectionId;
  PackStats st;
  auto plan = plan_pack(in, st);
  if (!plan) return std::unexpected(std::move(plan.error()));
  std::vector<std::byte> seqs = sequences_section(in, *plan);
  FragmentWriter fragments(in, *plan, sink, seqs, st, progress);
  auto end = fragments.write_all();
  if (!end) return std::unexpected(std::move(end.error()));
  plan->size[SectionId::fragments] = *end - plan->offset[SectionId::fragments];
  plan->checksum[SectionId::fragments] = fragments.checksum();
  st.file_bytes = *end;

  const std::vector<std::byte> skel = skeleton_section(in.skeleton, *plan);
  fmt::PerSection<std::span<const std::byte>> meta;
  meta[SectionId::strings] = plan->strings.bytes;
  meta[SectionId::skeleton] = skel;
  meta[SectionId::index] = in.index_section;
  meta[SectionId::sequences] = seqs;
  meta[SectionId::face] = in.face_section;
  for (const SectionId id : fmt::kSectionOrder) {
    if (id == SectionId::fragments) continue;
    assert(meta[id].size() == plan->size[id]);
    plan->checksum[id] = hash(meta[id]);
    if (auto ok = sink.write_at(plan->offset[id], meta[id]); !ok)
      return std::unexpected(std::move(ok.error()));
  }
  if (auto ok = sink.write_at(0, header(in.format_version, *plan, st.file_bytes)); !ok)
    return std::unexpected(std::move(ok.error()));
  if (auto ok = sink.finish(st.file_bytes); !ok) return std::unexpected(std::move(ok.error()));
  return st;
}

}  // namespace

Result<std::vector<std::byte>> build_pack_bytes(const PackInput& input, PackStats* stats) {
  if (auto ok = validate(input); !ok) return std::unexpected(std::move(ok.error()));
  MemorySink sink;
  auto st = write_to(input, sink, {});
  if (!st) return std::unexpected(std::move(st.error()));
  if (stats != nullptr) *stats = *st;
  return std::move(sink.data);
}

Result<PackStats> write_pack(const PackInput& input, const std::filesystem::path& out, ProgressFn progress) {
  if (auto ok = validate(input); !ok) return std::unexpected(std::move(ok.error()));
  const std::string tmp = out.string() + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail(ErrorCode::io, tmp, strfmt("cannot create: {}", std::strerror(errno)));
  auto failed = [&](Error e, bool close_fd) -> Result<PackStats> {
    if (close_fd) ::close(fd);
    ::unlink(tmp.c_str());
    return std::unexpected(std::move(e));
  };
  FileSink sink(fd, tmp);
  auto st = write_to(input, sink, progress);
  if (!st) return failed(std::move(st.error()), true);
  if (::fsync(fd) != 0)
    return failed(Error{ErrorCode::io, tmp, strfmt("cannot fsync: {}", std::strerror(errno))}, true);
  if (::close(fd) != 0)
    return failed(Error{ErrorCode::io, tmp, strfmt("cannot close: {}", std::strerror(errno))}, false);
  if (::rename(tmp.c_str(), out.c_str()) != 0)
    return failed(
        Error{ErrorCode::io, out.string(), strfmt("cannot rename {} over it: {}", tmp, std::strerror(errno))},
        false);
  const std::filesystem::path dir = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0 || ::fsync(dfd) != 0) {
    const int err = errno;
    if (dfd >= 0) ::close(dfd);
    return fail(
        ErrorCode::io, dir.string(),
        strfmt("the pack was renamed into place but the folder could not be synced: {}", std::strerror(err)));
  }
  ::close(dfd);
  return st;
}

}  // namespace signcom::packer
