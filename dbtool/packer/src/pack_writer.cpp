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
using fmt::store;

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
  std::pair<std::uint32_t, std::uint32_t> add(const std::string& s) {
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

void store_ref(std::span<std::byte> b, std::size_t at, std::pair<std::uint32_t, std::uint32_t> ref) {
  store(b, at, ref.first);
  store(b, at + 4, ref.second);
}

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

Result<PackStats> write_to(const PackInput& in, Sink& sink, const ProgressFn& progress) {
  const Skeleton& k = in.skeleton;
  const std::uint32_t ff = in.fragment_frames;
  const std::vector<std::uint8_t> animated = in.sequences.empty()
                                                 ? std::vector<std::uint8_t>(k.joint_count(), 0)
                                                 : in.sequences[0].motion->animated_translation;

  // Part layouts: the part's joints in index order and those with animated translation.
  std::array<std::vector<std::uint16_t>, kBodyPartCount> part_joints, part_translated;
  for (std::size_t j = 0; j < k.joint_count(); ++j) {
    const auto p = static_cast<std::size_t>(k.parts[j]);
    part_joints[p].push_back(static_cast<std::uint16_t>(j));
    if (animated[j] != 0) part_translated[p].push_back(static_cast<std::uint16_t>(j));
  }
  const PartMask jparts = joint_parts(k);
  // Each joint's rotations are quantised in proportion to its lever (its effect on model space).
  const std::vector<float> precision = rotation_precision_from_skeleton(k);

  // Strings and counts, then the layout: every metadata size is known before any fragment is encoded.
  StringTable strings;
  const auto unit_ref = strings.add(in.unit);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> joint_refs, seq_refs, label_refs;
  for (const std::string& n : k.names) joint_refs.push_back(strings.add(n));
  std::uint64_t fragment_count = 0, block_count = 0;
  PackStats st;
  for (const SequenceInput& s : in.sequences) {
    seq_refs.push_back(strings.add(s.name));
    if (s.face != nullptr)
      for (const std::string& l : s.face->labels) label_refs.push_back(strings.add(l));
    const std::uint64_t blocks = (s.motion->frame_count - 1) / ff + 1;
    const PartMask parts = jparts | (marker_count(s) > 0 ? part_bit(BodyPart::Face) : PartMask{0});
    fragment_count += blocks * static_cast<std::uint64_t>(std::popcount(parts));
    block_count += blocks;
    st.frames += s.motion->frame_count;
    st.raw_motion_bytes += std::uint64_t{s.motion->frame_count} * (12 + 16 * k.joint_count());
    st.raw_face_bytes += std::uint64_t{s.motion->frame_count} * 12 * marker_count(s);
  }
  if (fragment_count > 0xFFFFFFFEu || label_refs.size() > 0xFFFFFFFFu || strings.bytes.size() > 0xFFFFFFFFu)
    return fail(ErrorCode::unsupported, "pack input",
                "more fragments, labels or string bytes than 32 bits count");
  st.raw_bytes = st.raw_motion_bytes + st.raw_face_bytes;
  st.sequences = in.sequences.size();
  st.fragments = fragment_count;

  std::array<std::uint64_t, fmt::kSectionCount> off{}, size{}, sum{};
  size[0] = strings.bytes.size();
  size[1] = fmt::kSkeletonHeaderSize + k.joint_count() * fmt::kJointRecordSize +
            k.end_sites.size() * fmt::kEndSiteRecordSize;
  size[2] = in.index_section.size();
  const std::uint64_t labels_at = fmt::kSequencesHeaderSize + in.sequences.size() * fmt::kSequenceRecordSize;
  const std::uint64_t frags_at = labels_at + label_refs.size() * fmt::kStringRefSize;
  const std::uint64_t blocks_at = frags_at + fragment_count * fmt::kFragmentRecordSize;
  size[3] = blocks_at + (in.format_version == fmt::kVersion1 ? 0 : block_count * fmt::kBlockRecordSize);
  size[4] = in.face_section.size();
  std::uint64_t end = fmt::kHeaderSize;
  for (std::size_t i = 0; i < 5; ++i) {
    off[i] = align_up(end, fmt::kSectionAlignment);
    end = off[i] + size[i];
  }
  off[5] = align_up(end, in.format_version == fmt::kVersion1 ? fmt::kPageSize : fmt::kPayloadAlignment);
  st.metadata_bytes = off[5];

  // Fragment records are in table order (sequence, part ascending, block); payloads are in that
  // order in version 1 (each on its own page) and block by block in version 2 (the parts of a block
  // back to back in one extent placed by format::place_extent).
  std::vector<std::byte> seqs(size[3]);
  store(std::span(seqs), 0, static_cast<std::uint32_t>(in.sequences.size()));
  store(std::span(seqs), 4, ff);
  store(std::span(seqs), 8, static_cast<std::uint32_t>(fragment_count));
  store(std::span(seqs), 12, static_cast<std::uint32_t>(label_refs.size()));
  for (std::size_t i = 0; i < label_refs.size(); ++i)
    store_ref(seqs, labels_at + i * fmt::kStringRefSize, label_refs[i]);
  XxhState frag_hash;
  static constexpr std::array<std::byte, fmt::kPageSize> kZeros{};
  SourceBuffers buffers;
  std::uint64_t at = off[5];
  std::uint32_t fragment = 0, label_first = 0, block_first = 0;
  std::size_t done = 0;
  // Zeros of the fragments section from `at` up to `to`.
  auto pad_to = [&](std::uint64_t to) -> Result<void> {
    assert(to >= at && to - at <= kZeros.size());
    const auto zeros = std::span(kZeros).first(static_cast<std::size_t>(to - at));
    if (auto ok = sink.write_at(at, zeros); !ok) return ok;
    XXH3_64bits_update(frag_hash.s, zeros.data(), zeros.size());
    st.padding_bytes += zeros.size();
    at = to;
    return {};
  };
  auto encode = [&](std::size_t i, BodyPart part, std::uint32_t b, std::uint32_t count)
      -> Result<std::vector<std::byte>> {
    const SequenceInput& s = in.sequences[i];
    const auto p = static_cast<std::size_t>(part);
    const FragmentSource src =
        gather(s, part, part_joints[p], part_translated[p], precision, b * ff, count, buffers);
    const std::string fw = strfmt("{}: fragment part {} #{}", seq_where(i, s), to_string(part), b);
    auto payload = encode_fragment(src, in.codec);
    if (!payload) {
      Error e = std::move(payload.error());
      e.message = (e.where.empty() ? "" : e.where + ": ") + e.message;
      e.where = fw;
      return std::unexpected(std::move(e));
    }
    if (payload->empty() || payload->size() > 0xFFFFFFFFu)
      return fail(ErrorCode::bad_value, fw, strfmt("the encoder gave {} bytes", payload->size()));
    return payload;
  };
  // Writes `payload` at `at` and its record (table index `index`).
  auto place = [&](std::uint32_t index, std::span<const std::byte> payload, BodyPart part, std::uint32_t first,
                   std::uint32_t count, std::size_t i) -> Result<void> {
    if (auto ok = sink.write_at(at, payload); !ok) return ok;
    XXH3_64bits_update(frag_hash.s, payload.data(), payload.size());
    const std::size_t fr = frags_at + std::size_t{index} * fmt::kFragmentRecordSize;
    store(std::span(seqs), fr + fmt::frag::kOffsetAt, at);
    store(std::span(seqs), fr + fmt::frag::kSizeAt, static_cast<std::uint32_t>(payload.size()));
    store(std::span(seqs), fr + fmt::frag::kFirstFrameAt, first);
    store(std::span(seqs), fr + fmt::frag::kFrameCountAt, count);
    store(std::span(seqs), fr + fmt::frag::kPartAt, static_cast<std::uint8_t>(part));
    store(std::span(seqs), fr + fmt::frag::kChecksumAt, hash(payload));
    st.packed_bytes += payload.size();
    if (part == BodyPart::Face) st.packed_face_bytes += payload.size();
    at += payload.size();
    ++done;
    if (progress && !progress(PackProgress{done, fragment_count, i}))
      return fail(ErrorCode::io, "pack output", "cancelled by the progress callback");
    return {};
  };
  std::vector<std::vector<std::byte>> block_payloads(kBodyPartCount);
  for (std::size_t i = 0; i < in.sequences.size(); ++i) {
    const SequenceInput& s = in.sequences[i];
    const std::uint32_t frames = s.motion->frame_count;
    const std::uint32_t blocks = (frames - 1) / ff + 1;
    const std::size_t rec = fmt::kSequencesHeaderSize + i * fmt::kSequenceRecordSize;
    store_ref(seqs, rec + fmt::seq::kNameAt, seq_refs[i]);
    store(std::span(seqs), rec + fmt::seq::kFrameCountAt, frames);
    store(std::span(seqs), rec + fmt::seq::kMarkerCountAt, static_cast<std::uint32_t>(marker_count(s)));
    store(std::span(seqs), rec + fmt::seq::kRateAt, 1.0 / s.motion->frame_time);
    store(std::span(seqs), rec + fmt::seq::kMarkerLabelFirstAt, label_first);
    store(std::span(seqs), rec + fmt::seq::kBlockCountAt, blocks);
    label_first += static_cast<std::uint32_t>(marker_count(s));
    const PartMask parts = jparts | (marker_count(s) > 0 ? part_bit(BodyPart::Face) : PartMask{0});
    std::array<std::uint32_t, kBodyPartCount> part_first{};
    for (std::size_t p = 0; p < kBodyPartCount; ++p) {
      const bool present = (parts & part_bit(static_cast<BodyPart>(p))) != 0;
      part_first[p] = present ? fragment : fmt::kNoFragment;
      if (present) fragment += blocks;
      store(std::span(seqs), rec + fmt::seq::kPartFirstAt + 4 * p, part_first[p]);
    }
    if (in.format_version == fmt::kVersion1) {
      for (std::size_t p = 0; p < kBodyPartCount; ++p) {
        if (part_first[p] == fmt::kNoFragment) continue;
        const auto part = static_cast<BodyPart>(p);
        for (std::uint32_t b = 0; b < blocks; ++b) {
          const std::uint32_t count = std::min(ff, frames - b * ff);
          auto payload = encode(i, part, b, count);
          if (!payload) return std::unexpected(std::move(payload.error()));
          if (auto ok = place(part_first[p] + b, *payload, part, b * ff, count, i); !ok)
            return std::unexpected(std::move(ok.error()));
          if (auto ok = pad_to(align_up(at, fmt::kPageSize)); !ok) return std::unexpected(std::move(ok.error()));
        }
      }
      continue;
    }
    for (std::uint32_t b = 0; b < blocks; ++b, ++block_first) {
      const std::uint32_t count = std::min(ff, frames - b * ff);
      std::uint64_t extent = 0;
      for (std::size_t p = 0; p < kBodyPartCount; ++p) {
        block_payloads[p].clear();
        if (part_first[p] == fmt::kNoFragment) continue;
        auto payload = encode(i, static_cast<BodyPart>(p), b, count);
        if (!payload) return std::unexpected(std::move(payload.error()));
        block_payloads[p] = std::move(*payload);
        extent = align_up(extent, fmt::kPayloadAlignment) + block_payloads[p].size();
      }
      if (extent > 0xFFFFFFFFu)
        return fail(ErrorCode::unsupported, seq_where(i, s), strfmt("block {} holds {} bytes, more than 32 bits count", b, extent));
      const std::uint64_t start = fmt::place_extent(at, extent, fmt::kPageSize);
      if (auto ok = pad_to(start); !ok) return std::unexpected(std::move(ok.error()));
      const std::size_t br = blocks_at + std::size_t{block_first} * fmt::kBlockRecordSize;
      store(std::span(seqs), br + fmt::block::kOffsetAt, start);
      store(std::span(seqs), br + fmt::block::kSizeAt, static_cast<std::uint32_t>(extent));
      for (std::size_t p = 0; p < kBodyPartCount; ++p) {
        if (part_first[p] == fmt::kNoFragment) continue;
        if (auto ok = pad_to(align_up(at, fmt::kPayloadAlignment)); !ok) return std::unexpected(std::move(ok.error()));
        if (auto ok = place(part_first[p] + b, block_payloads[p], static_cast<BodyPart>(p), b * ff, count, i); !ok)
          return std::unexpected(std::move(ok.error()));
      }
      assert(at == start + extent);
    }
  }
  size[5] = at - off[5];
  sum[5] = XXH3_64bits_digest(frag_hash.s);
  st.file_bytes = at;

  // Skeleton section.
  std::vector<std::byte> skel(size[1]);
  store(std::span(skel), 0, static_cast<std::uint32_t>(k.joint_count()));
  store(std::span(skel), 4, static_cast<std::uint32_t>(k.end_sites.size()));
  store_ref(skel, 8, unit_ref);
  for (std::size_t j = 0; j < k.joint_count(); ++j) {
    const std::size_t r = fmt::kSkeletonHeaderSize + j * fmt::kJointRecordSize;
    store_ref(skel, r, joint_refs[j]);
    store(std::span(skel), r + 8, k.parents[j]);
    store(std::span(skel), r + 10, static_cast<std::uint8_t>(k.parts[j]));
    store(std::span(skel), r + 11,
          static_cast<std::uint8_t>(animated[j] != 0 ? fmt::kJointAnimatedTranslation : 0));
    for (int c = 0; c < 3; ++c)
      store(std::span(skel), r + 12 + 4 * static_cast<std::size_t>(c), k.offsets[j][c]);
  }
  for (std::size_t e = 0; e < k.end_sites.size(); ++e) {
    const std::size_t r =
        fmt::kSkeletonHeaderSize + k.joint_count() * fmt::kJointRecordSize + e * fmt::kEndSiteRecordSize;
    store(std::span(skel), r, k.end_sites[e].parent);
    for (int c = 0; c < 3; ++c)
      store(std::span(skel), r + 4 + 4 * static_cast<std::size_t>(c), k.end_sites[e].offset[c]);
  }

  const std::array<std::span<const std::byte>, 5> meta = {strings.bytes, skel, in.index_section, seqs,
                                                          in.face_section};
  for (std::size_t i = 0; i < 5; ++i) {
    assert(meta[i].size() == size[i]);
    sum[i] = hash(meta[i]);
    if (auto ok = sink.write_at(off[i], meta[i]); !ok) return std::unexpected(std::move(ok.error()));
  }

  std::array<std::byte, fmt::kHeaderSize> h{};
  std::memcpy(h.data(), fmt::kMagic, 4);
  store(std::span(h), fmt::header::kVersionAt, in.format_version);
  store(std::span(h), fmt::header::kPageSizeAt, fmt::kPageSize);
  store(std::span(h), fmt::header::kFlagsAt, std::uint32_t{0});
  store(std::span(h), fmt::header::kFileSizeAt, st.file_bytes);
  store(std::span(h), fmt::header::kSectionCountAt, fmt::kSectionCount);
  for (std::uint32_t i = 0; i < fmt::kSectionCount; ++i) {
    const std::size_t d = fmt::kHeaderFixedSize + i * fmt::kDirectoryEntrySize;
    store(std::span(h), d + fmt::dir::kIdAt, i + 1);
    store(std::span(h), d + fmt::dir::kOffsetAt, off[i]);
    store(std::span(h), d + fmt::dir::kSizeAt, size[i]);
    store(std::span(h), d + fmt::dir::kChecksumAt, sum[i]);
  }
  store(std::span(h), fmt::header::kHeaderChecksumAt, hash(h));
  if (auto ok = sink.write_at(0, h); !ok) return std::unexpected(std::move(ok.error()));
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
