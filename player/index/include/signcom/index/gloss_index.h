#pragma once
// The semantic index (the paper's Fig. 7): gloss -> one-to-many MotionIDs.
// dbtool builds it once from annotation entries (GlossIndexBuilder) and serialises it into a
// versioned little-endian byte blob (docs/index-format.md) that the pack stores as its index
// section; the player parses the blob (GlossIndex::parse, safe on arbitrary bytes) into compact
// arrays and answers queries without allocating.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "signcom/core/body_part.h"
#include "signcom/core/error.h"

namespace signcom::index {

// Version written by GlossIndexBuilder and the only one GlossIndex::parse accepts.
inline constexpr std::uint16_t kIndexFormatVersion = 1;
// The blob's first four bytes.
inline constexpr std::array<char, 4> kIndexMagic = {'S', 'C', 'I', 'X'};
// The most glosses one AND/OR query may name.
inline constexpr std::size_t kMaxQueryGlosses = 8;

// One recorded instance of a gloss: frames [frame_in, frame_out) of sequence `sequence` (the take's
// index in the corpus, the pack's sequence number), on the body parts `parts`.
struct MotionId {
  std::uint32_t gloss = 0;        // index into the gloss table (GlossIndex::gloss_name)
  std::uint32_t sequence = 0;     // take index
  std::uint32_t frame_in = 0;     // first frame, inclusive
  std::uint32_t frame_out = 0;    // one past the last frame; frame_out > frame_in
  PartMask parts = 0;             // leaf parts the annotation's tier drives; never 0
  std::uint16_t tier = 0;         // index into the tier table (GlossIndex::tier_name)
  std::uint32_t first_field = 0;  // first of field_count entries of the field table
  std::uint32_t field_count = 0;

  std::uint32_t frame_count() const { return frame_out - frame_in; }
  friend bool operator==(const MotionId&, const MotionId&) = default;
};

// An annotation attribute ("phonetic" = "B-hand", "grammatical" = "plural"). Views into the index
// that made it: valid while that GlossIndex lives and is not assigned to.
struct Field {
  std::string_view key;
  std::string_view value;
};

// A gloss of the index with the number of its recorded instances.
struct GlossCount {
  std::string_view gloss;  // view into the index
  std::uint32_t count = 0;
};

// How a motion's parts must relate to a filter's mask.
enum class PartMatch : std::uint8_t {
  intersects,  // the motion drives at least one part of the mask (the default)
  within,      // every part the motion drives is in the mask
};

struct PartFilter {
  PartMask mask = kAllPartsMask;
  PartMatch match = PartMatch::intersects;

  bool accepts(PartMask parts) const {
    return match == PartMatch::intersects ? (parts & mask) != 0 : (parts & ~mask) == 0;
  }
};

// The semantic index, parsed. Copyable and movable; queries are const, allocate nothing (except the
// vector conveniences) and may run from several threads at once.
class GlossIndex {
 public:
  GlossIndex() = default;

  // Parses a blob written by GlossIndexBuilder. Safe on arbitrary bytes: every count, offset and
  // size is checked; errors are bad_magic, bad_version, truncated (the blob is shorter than its
  // header says), out_of_bounds (a string or table reference outside its table), bad_value
  // (unsorted or duplicate glosses, empty ranges, unknown parts, trailing bytes), with `where`
  // = "index@byte N" naming the offending offset. The result copies what it needs: `bytes` may be
  // released afterwards.
  static Result<GlossIndex> parse(std::span<const std::byte> bytes);

  std::size_t gloss_count() const { return glosses_.size(); }
  std::size_t motion_count() const { return motions_.size(); }
  std::size_t tier_count() const { return tiers_.size(); }

  // Gloss i of the sorted table (byte order, case-sensitive); i < gloss_count().
  std::string_view gloss_name(std::uint32_t i) const;
  // Tier t of the tier table; t < tier_count().
  std::string_view tier_name(std::uint16_t t) const;

  // Index of `gloss` in the gloss table (exact, case-sensitive; binary search), or nullopt.
  std::optional<std::uint32_t> find_gloss(std::string_view gloss) const;

  // The instances of `gloss`, sorted by (sequence, frame_in, frame_out); empty when unknown.
  std::span<const MotionId> find(std::string_view gloss) const;
  // The instances of gloss i; i < gloss_count().
  std::span<const MotionId> motions_of(std::uint32_t gloss) const;
  // Every instance, grouped by gloss in table order.
  std::span<const MotionId> motions() const { return motions_; }

  // Fields of `m` (which must come from this index), in the order the builder stored them.
  Field field(const MotionId& m, std::uint32_t k) const;  // k < m.field_count
  // Value of the first field of `m` named `key`, or nullopt.
  std::optional<std::string_view> field_value(const MotionId& m, std::string_view key) const;

  // Every gloss with its instance count, in table order.
  std::vector<GlossCount> list_glosses() const;

  // OR: the instances of any of `glosses` (a gloss named twice counts once) that pass `filter`,
  // in the order the glosses are named, each gloss's instances in find() order. Writes the first
  // out.size() results to `out` and returns how many there are. Unknown glosses contribute none.
  // At most kMaxQueryGlosses glosses (assert).
  std::size_t query_any(std::span<const std::string_view> glosses, PartFilter filter,
                        std::span<MotionId> out) const;

  // AND: co-occurrences. A match is one instance of each named gloss (position k of the query gets
  // an instance of glosses[k], all distinct instances), all in the same sequence, all passing
  // `filter`, whose frame ranges share at least one frame (for example RH gloss X signed while the LH
  // signs Y). Each match is written as glosses.size() consecutive MotionIds in query order; the
  // function writes the first out.size() / glosses.size() matches and returns how many matches
  // there are. Matches come in a deterministic order (by the position and instance that starts the
  // common range). A one-gloss AND is find() filtered. An unknown gloss gives no match.
  // At most kMaxQueryGlosses glosses (assert).
  std::size_t query_all(std::span<const std::string_view> glosses, PartFilter filter,
                        std::span<MotionId> out) const;

  // Allocating conveniences over the two queries above (offline tools, tests).
  std::vector<MotionId> any_of(std::span<const std::string_view> glosses, PartFilter filter = {}) const;
  std::vector<MotionId> all_of(std::span<const std::string_view> glosses, PartFilter filter = {}) const;

 private:
  struct StringRef {
    std::uint32_t offset = 0;
    std::uint32_t length = 0;
  };
  struct GlossRecord {
    StringRef name;
    std::uint32_t first_motion = 0;
    std::uint32_t motion_count = 0;
  };
  struct FieldRecord {
    StringRef key;
    StringRef value;
  };
  friend class IndexParser;

  std::string_view view(StringRef s) const { return {strings_.data() + s.offset, s.length}; }

  std::vector<char> strings_;
  std::vector<GlossRecord> glosses_;
  std::vector<StringRef> tiers_;
  std::vector<MotionId> motions_;
  std::vector<FieldRecord> fields_;
};

// One annotation as the corpus loader found it: what the builder turns into a MotionId.
struct IndexEntry {
  std::string gloss;
  std::uint32_t sequence = 0;
  std::uint32_t frame_in = 0;   // inclusive
  std::uint32_t frame_out = 0;  // exclusive, > frame_in
  PartMask parts = 0;
  std::string tier;
  std::vector<std::pair<std::string, std::string>> fields;  // key, value; keys non-empty
};

// Collects entries and writes the blob. The bytes depend only on the set of entries, not on the
// order of add() calls: glosses are sorted by bytes, each gloss's instances by (sequence, frame_in,
// frame_out, tier, parts, fields).
class GlossIndexBuilder {
 public:
  void add(IndexEntry entry) { entries_.push_back(std::move(entry)); }
  std::size_t size() const { return entries_.size(); }

  // The blob (docs/index-format.md). Errors (bad_value, where = "index entry N", N the add() order)
  // for an empty gloss, an empty frame range, no parts or parts outside kAllPartsMask, an empty field
  // key; unsupported when a table outgrows its 32-bit (or 16-bit tier) field.
  Result<std::vector<std::byte>> serialise() const;

  // serialise() then GlossIndex::parse().
  Result<GlossIndex> build() const;

 private:
  std::vector<IndexEntry> entries_;
};

}  // namespace signcom::index
