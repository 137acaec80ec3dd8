// GlossIndexBuilder: entries -> the blob of docs/index-format.md.

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <tuple>

#include "format.h"
#include "signcom/index/gloss_index.h"

namespace signcom::index {
namespace {

constexpr std::uint64_t kU32Max = std::numeric_limits<std::uint32_t>::max();

// Interns strings into one byte table; equal strings share their bytes.
class StringTable {
 public:
  std::pair<std::uint32_t, std::uint32_t> add(const std::string& s) {
    auto [it, inserted] = offsets_.try_emplace(s, 0);
    if (inserted) {
      it->second = bytes_.size();
      bytes_.append(s);
    }
    return {static_cast<std::uint32_t>(it->second), static_cast<std::uint32_t>(s.size())};
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::map<std::string, std::size_t> offsets_;
  std::string bytes_;
};

Result<void> check_entry(const IndexEntry& e, std::size_t i) {
  const std::string where = "index entry " + std::to_string(i);
  if (e.gloss.empty()) return fail(ErrorCode::bad_value, where, "empty gloss, expected a gloss name");
  if (e.frame_out <= e.frame_in)
    return fail(ErrorCode::bad_value, where,
                "gloss '" + e.gloss + "': frame range [" + std::to_string(e.frame_in) + ", " +
                    std::to_string(e.frame_out) + ") is empty, expected frame_out > frame_in");
  if (e.parts == 0 || (e.parts & ~kAllPartsMask) != 0)
    return fail(ErrorCode::bad_value, where,
                "gloss '" + e.gloss + "': parts mask " + std::to_string(e.parts) +
                    ", expected a non-empty subset of the " + std::to_string(kBodyPartCount) + " leaf parts");
  for (const auto& [key, value] : e.fields)
    if (key.empty())
      return fail(ErrorCode::bad_value, where, "gloss '" + e.gloss + "': a field has an empty key");
  return {};
}

}  // namespace

Result<std::vector<std::byte>> GlossIndexBuilder::serialise() const {
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (auto ok = check_entry(entries_[i], i); !ok) return std::unexpected(ok.error());

  // Order: gloss bytes, then (sequence, frame_in, frame_out, tier, parts, fields).
  std::vector<const IndexEntry*> order(entries_.size());
  std::transform(entries_.begin(), entries_.end(), order.begin(), [](const IndexEntry& e) { return &e; });
  std::sort(order.begin(), order.end(), [](const IndexEntry* a, const IndexEntry* b) {
    return std::tie(a->gloss, a->sequence, a->frame_in, a->frame_out, a->tier, a->parts, a->fields) <
           std::tie(b->gloss, b->sequence, b->frame_in, b->frame_out, b->tier, b->parts, b->fields);
  });

  // Tiers: unique names in byte order.
  std::vector<std::string> tiers;
  for (const IndexEntry& e : entries_) tiers.push_back(e.tier);
  std::sort(tiers.begin(), tiers.end());
  tiers.erase(std::unique(tiers.begin(), tiers.end()), tiers.end());
  if (tiers.size() > std::numeric_limits<std::uint16_t>::max())
    return fail(ErrorCode::unsupported, "index", std::to_string(tiers.size()) + " tiers, at most 65535 fit");

  std::size_t gloss_count = 0, field_count = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || order[i]->gloss != order[i - 1]->gloss) ++gloss_count;
    field_count += order[i]->fields.size();
  }

  StringTable strings;
  // Strings first so that their total size is known; order of interning fixes the bytes.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> tier_refs;
  for (const std::string& t : tiers) tier_refs.push_back(strings.add(t));

  const std::uint64_t tables = format::kHeaderSize + format::kGlossRecordSize * std::uint64_t{gloss_count} +
                               format::kTierRecordSize * std::uint64_t{tiers.size()} +
                               format::kMotionRecordSize * std::uint64_t{order.size()} +
                               format::kFieldRecordSize * std::uint64_t{field_count};
  if (tables > kU32Max) return fail(ErrorCode::unsupported, "index", "tables exceed 4 GiB");

  std::vector<std::byte> blob(static_cast<std::size_t>(tables));
  std::span<std::byte> b(blob);
  const std::size_t gloss_at = format::kHeaderSize;
  const std::size_t tier_at = gloss_at + format::kGlossRecordSize * gloss_count;
  const std::size_t motion_at = tier_at + format::kTierRecordSize * tiers.size();
  const std::size_t field_at = motion_at + format::kMotionRecordSize * order.size();

  for (std::size_t t = 0; t < tiers.size(); ++t) {
    format::write_u32(b, tier_at + t * format::kTierRecordSize, tier_refs[t].first);
    format::write_u32(b, tier_at + t * format::kTierRecordSize + 4, tier_refs[t].second);
  }
  std::size_t g = 0, f = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const IndexEntry& e = *order[i];
    if (i == 0 || e.gloss != order[i - 1]->gloss) {
      if (i != 0) ++g;
      const auto name = strings.add(e.gloss);
      const std::size_t at = gloss_at + g * format::kGlossRecordSize;
      format::write_u32(b, at, name.first);
      format::write_u32(b, at + 4, name.second);
      format::write_u32(b, at + 8, static_cast<std::uint32_t>(i));
      format::write_u32(b, at + 12, 0);
    }
    const std::size_t gat = gloss_at + g * format::kGlossRecordSize;
    format::write_u32(b, gat + 12, format::read_u32(b, gat + 12) + 1);

    const auto tier =
        static_cast<std::uint16_t>(std::lower_bound(tiers.begin(), tiers.end(), e.tier) - tiers.begin());
    const std::size_t at = motion_at + i * format::kMotionRecordSize;
    format::write_u32(b, at, e.sequence);
    format::write_u32(b, at + 4, e.frame_in);
    format::write_u32(b, at + 8, e.frame_out);
    format::write_u16(b, at + 12, e.parts);
    format::write_u16(b, at + 14, tier);
    format::write_u32(b, at + 16, static_cast<std::uint32_t>(f));
    format::write_u32(b, at + 20, static_cast<std::uint32_t>(e.fields.size()));
    for (const auto& [key, value] : e.fields) {
      const auto k = strings.add(key);
      const auto v = strings.add(value);
      const std::size_t fat = field_at + f * format::kFieldRecordSize;
      format::write_u32(b, fat, k.first);
      format::write_u32(b, fat + 4, k.second);
      format::write_u32(b, fat + 8, v.first);
      format::write_u32(b, fat + 12, v.second);
      ++f;
    }
  }

  const std::uint64_t total = tables + strings.bytes().size();
  if (total > kU32Max) return fail(ErrorCode::unsupported, "index", "index exceeds 4 GiB");
  blob.resize(static_cast<std::size_t>(total));
  b = std::span<std::byte>(blob);
  std::transform(strings.bytes().begin(), strings.bytes().end(),
                 blob.begin() + static_cast<std::ptrdiff_t>(tables),
                 [](char c) { return static_cast<std::byte>(c); });

  for (std::size_t i = 0; i < kIndexMagic.size(); ++i) blob[i] = static_cast<std::byte>(kIndexMagic[i]);
  format::write_u16(b, format::kOffVersion, kIndexFormatVersion);
  format::write_u16(b, format::kOffFlags, 0);
  format::write_u32(b, format::kOffGlossCount, static_cast<std::uint32_t>(gloss_count));
  format::write_u32(b, format::kOffMotionCount, static_cast<std::uint32_t>(order.size()));
  format::write_u32(b, format::kOffTierCount, static_cast<std::uint32_t>(tiers.size()));
  format::write_u32(b, format::kOffFieldCount, static_cast<std::uint32_t>(field_count));
  format::write_u32(b, format::kOffStringBytes, static_cast<std::uint32_t>(strings.bytes().size()));
  format::write_u32(b, format::kOffTotalSize, static_cast<std::uint32_t>(total));
  return blob;
}

Result<GlossIndex> GlossIndexBuilder::build() const {
  auto blob = serialise();
  if (!blob) return std::unexpected(blob.error());
  return GlossIndex::parse(*blob);
}

}  // namespace signcom::index
