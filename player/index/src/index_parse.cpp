// GlossIndex::parse: the blob of docs/index-format.md -> compact arrays, checking every byte used.

#include <string>

#include "format.h"
#include "signcom/index/gloss_index.h"

namespace signcom::index {

namespace {
std::string at_byte(std::uint64_t offset) {
  return "index@byte " + std::to_string(offset);
}
}  // namespace

// Reads one blob; a friend of GlossIndex so that it fills the private arrays directly.
class IndexParser {
 public:
  explicit IndexParser(std::span<const std::byte> bytes) : b_(bytes) {}

  Result<GlossIndex> run() {
    using namespace format;
    if (b_.size() < kHeaderSize)
      return fail(ErrorCode::truncated, at_byte(b_.size()),
                  "index of " + std::to_string(b_.size()) + " bytes, expected a header of " +
                      std::to_string(kHeaderSize) + " bytes");
    for (std::size_t i = 0; i < kIndexMagic.size(); ++i)
      if (b_[i] != static_cast<std::byte>(kIndexMagic[i]))
        return fail(ErrorCode::bad_magic, at_byte(i), "index does not start with magic 'SCIX'");
    const std::uint16_t version = read_u16(b_, kOffVersion);
    if (version != kIndexFormatVersion)
      return fail(ErrorCode::bad_version, at_byte(kOffVersion),
                  "unsupported index version " + std::to_string(version) + ", expected " +
                      std::to_string(kIndexFormatVersion));
    if (const auto flags = read_u16(b_, kOffFlags); flags != 0)
      return fail(ErrorCode::unsupported, at_byte(kOffFlags),
                  "index flags " + std::to_string(flags) + ", expected 0");
    const std::uint64_t gloss_count = read_u32(b_, kOffGlossCount);
    const std::uint64_t motion_count = read_u32(b_, kOffMotionCount);
    const std::uint64_t tier_count = read_u32(b_, kOffTierCount);
    const std::uint64_t field_count = read_u32(b_, kOffFieldCount);
    const std::uint64_t string_bytes = read_u32(b_, kOffStringBytes);
    const std::uint64_t total = read_u32(b_, kOffTotalSize);

    gloss_at_ = kHeaderSize;
    tier_at_ = gloss_at_ + kGlossRecordSize * gloss_count;
    motion_at_ = tier_at_ + kTierRecordSize * tier_count;
    field_at_ = motion_at_ + kMotionRecordSize * motion_count;
    string_at_ = field_at_ + kFieldRecordSize * field_count;
    const std::uint64_t expected = string_at_ + string_bytes;  // at most ~2^41: no overflow
    if (total != expected)
      return fail(ErrorCode::bad_value, at_byte(kOffTotalSize),
                  "index total size " + std::to_string(total) + " disagrees with its tables (" +
                      std::to_string(expected) + " bytes)");
    if (b_.size() < total)
      return fail(
          ErrorCode::truncated, at_byte(b_.size()),
          "index of " + std::to_string(b_.size()) + " bytes, its header announces " + std::to_string(total));
    if (b_.size() > total)
      return fail(ErrorCode::bad_value, at_byte(total),
                  std::to_string(b_.size() - total) + " trailing bytes after the index");
    if (gloss_count > motion_count)
      return fail(ErrorCode::bad_value, at_byte(kOffGlossCount),
                  std::to_string(gloss_count) + " glosses but " + std::to_string(motion_count) +
                      " motions, expected every gloss to have an instance");
    string_bytes_ = string_bytes;

    GlossIndex idx;
    idx.strings_.resize(static_cast<std::size_t>(string_bytes));
    for (std::size_t i = 0; i < string_bytes; ++i)
      idx.strings_[i] = static_cast<char>(b_[static_cast<std::size_t>(string_at_) + i]);

    idx.tiers_.resize(static_cast<std::size_t>(tier_count));
    for (std::size_t t = 0; t < tier_count; ++t) {
      auto s = string_ref(tier_at_ + t * kTierRecordSize);
      if (!s) return std::unexpected(s.error());
      idx.tiers_[t] = *s;
    }

    idx.fields_.resize(static_cast<std::size_t>(field_count));
    for (std::size_t f = 0; f < field_count; ++f) {
      const std::size_t at = static_cast<std::size_t>(field_at_) + f * kFieldRecordSize;
      auto key = string_ref(at);
      if (!key) return std::unexpected(key.error());
      if (key->length == 0) return fail(ErrorCode::bad_value, at_byte(at + 4), "field with an empty key");
      auto value = string_ref(at + 8);
      if (!value) return std::unexpected(value.error());
      idx.fields_[f] = {*key, *value};
    }

    idx.glosses_.resize(static_cast<std::size_t>(gloss_count));
    std::uint64_t next_motion = 0;
    for (std::size_t g = 0; g < gloss_count; ++g) {
      const std::size_t at = gloss_at_ + g * kGlossRecordSize;
      auto name = string_ref(at);
      if (!name) return std::unexpected(name.error());
      if (name->length == 0) return fail(ErrorCode::bad_value, at_byte(at + 4), "gloss with an empty name");
      if (g > 0 && !(idx.view(idx.glosses_[g - 1].name) < idx.view(*name)))
        return fail(ErrorCode::bad_value, at_byte(at),
                    "gloss '" + std::string(idx.view(*name)) + "' does not sort after '" +
                        std::string(idx.view(idx.glosses_[g - 1].name)) +
                        "', expected unique glosses in byte order");
      const std::uint32_t first = read_u32(b_, at + 8);
      const std::uint32_t count = read_u32(b_, at + 12);
      if (first != next_motion)
        return fail(ErrorCode::bad_value, at_byte(at + 8),
                    "gloss motions start at " + std::to_string(first) + ", expected " +
                        std::to_string(next_motion) + " (contiguous, in gloss order)");
      if (count == 0 || count > motion_count - next_motion)
        return fail(ErrorCode::out_of_bounds, at_byte(at + 12),
                    "gloss motion count " + std::to_string(count) + ", expected 1.." +
                        std::to_string(motion_count - next_motion));
      idx.glosses_[g] = {*name, first, count};
      next_motion += count;
    }
    if (next_motion != motion_count)
      return fail(ErrorCode::bad_value, at_byte(kOffMotionCount),
                  "glosses hold " + std::to_string(next_motion) + " motions, the header says " +
                      std::to_string(motion_count));

    idx.motions_.resize(static_cast<std::size_t>(motion_count));
    std::uint64_t next_field = 0;
    for (std::uint32_t g = 0; g < gloss_count; ++g) {
      const auto& rec = idx.glosses_[g];
      for (std::uint32_t i = rec.first_motion; i < rec.first_motion + rec.motion_count; ++i) {
        const std::size_t at = static_cast<std::size_t>(motion_at_) + std::size_t{i} * kMotionRecordSize;
        MotionId m;
        m.gloss = g;
        m.sequence = read_u32(b_, at);
        m.frame_in = read_u32(b_, at + 4);
        m.frame_out = read_u32(b_, at + 8);
        m.parts = read_u16(b_, at + 12);
        m.tier = read_u16(b_, at + 14);
        m.first_field = read_u32(b_, at + 16);
        m.field_count = read_u32(b_, at + 20);
        if (m.frame_out <= m.frame_in)
          return fail(ErrorCode::bad_value, at_byte(at + 4),
                      "motion frames [" + std::to_string(m.frame_in) + ", " + std::to_string(m.frame_out) +
                          ") are empty, expected frame_out > frame_in");
        if (m.parts == 0 || (m.parts & ~kAllPartsMask) != 0)
          return fail(ErrorCode::bad_value, at_byte(at + 12),
                      "motion parts mask " + std::to_string(m.parts) + ", expected a non-empty subset of " +
                          std::to_string(kAllPartsMask));
        if (m.tier >= tier_count)
          return fail(ErrorCode::out_of_bounds, at_byte(at + 14),
                      "motion tier " + std::to_string(m.tier) + ", expected < " + std::to_string(tier_count));
        if (m.first_field != next_field || m.field_count > field_count - next_field)
          return fail(ErrorCode::out_of_bounds, at_byte(at + 16),
                      "motion fields [" + std::to_string(m.first_field) + ", +" +
                          std::to_string(m.field_count) + "), expected to start at " +
                          std::to_string(next_field) + " within " + std::to_string(field_count) + " fields");
        if (i > rec.first_motion) {
          const MotionId& p = idx.motions_[i - 1];
          if (m.sequence < p.sequence || (m.sequence == p.sequence && m.frame_in < p.frame_in))
            return fail(ErrorCode::bad_value, at_byte(at),
                        "motion out of order, expected a gloss's motions sorted by (sequence, frame_in)");
        }
        next_field += m.field_count;
        idx.motions_[i] = m;
      }
    }
    if (next_field != field_count)
      return fail(ErrorCode::bad_value, at_byte(format::kOffFieldCount),
                  "motions hold " + std::to_string(next_field) + " fields, the header says " +
                      std::to_string(field_count));
    return idx;
  }

 private:
  // A (offset, length) pair at `at` that must lie inside the string table.
  Result<GlossIndex::StringRef> string_ref(std::size_t at) const {
    const std::uint32_t offset = format::read_u32(b_, at);
    const std::uint32_t length = format::read_u32(b_, at + 4);
    if (std::uint64_t{offset} + length > string_bytes_)
      return fail(ErrorCode::out_of_bounds, at_byte(at),
                  "string [" + std::to_string(offset) + ", +" + std::to_string(length) +
                      ") outside the string table of " + std::to_string(string_bytes_) + " bytes");
    return GlossIndex::StringRef{offset, length};
  }

  std::span<const std::byte> b_;
  std::uint64_t gloss_at_ = 0, tier_at_ = 0, motion_at_ = 0, field_at_ = 0, string_at_ = 0;
  std::uint64_t string_bytes_ = 0;
};

Result<GlossIndex> GlossIndex::parse(std::span<const std::byte> bytes) {
  return IndexParser(bytes).run();
}

}  // namespace signcom::index
