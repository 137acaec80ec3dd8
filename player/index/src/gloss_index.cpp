// GlossIndex lookups and the AND / OR queries.

#include <algorithm>
#include <cassert>

#include "signcom/index/gloss_index.h"

namespace signcom::index {

std::string_view GlossIndex::gloss_name(std::uint32_t i) const {
  assert(i < glosses_.size());
  return view(glosses_[i].name);
}

std::string_view GlossIndex::tier_name(std::uint16_t t) const {
  assert(t < tiers_.size());
  return view(tiers_[t]);
}

std::optional<std::uint32_t> GlossIndex::find_gloss(std::string_view gloss) const {
  const auto it =
      std::lower_bound(glosses_.begin(), glosses_.end(), gloss,
                       [this](const GlossRecord& r, std::string_view g) { return view(r.name) < g; });
  if (it == glosses_.end() || view(it->name) != gloss) return std::nullopt;
  return static_cast<std::uint32_t>(it - glosses_.begin());
}

std::span<const MotionId> GlossIndex::motions_of(std::uint32_t gloss) const {
  assert(gloss < glosses_.size());
  const GlossRecord& r = glosses_[gloss];
  return std::span<const MotionId>(motions_).subspan(r.first_motion, r.motion_count);
}

std::span<const MotionId> GlossIndex::find(std::string_view gloss) const {
  const auto g = find_gloss(gloss);
  return g ? motions_of(*g) : std::span<const MotionId>{};
}

Field GlossIndex::field(const MotionId& m, std::uint32_t k) const {
  assert(k < m.field_count && std::size_t{m.first_field} + k < fields_.size());
  const FieldRecord& f = fields_[m.first_field + k];
  return {view(f.key), view(f.value)};
}

std::optional<std::string_view> GlossIndex::field_value(const MotionId& m, std::string_view key) const {
  for (std::uint32_t k = 0; k < m.field_count; ++k) {
    const Field f = field(m, k);
    if (f.key == key) return f.value;
  }
  return std::nullopt;
}

std::vector<GlossCount> GlossIndex::list_glosses() const {
  std::vector<GlossCount> out;
  out.reserve(glosses_.size());
  for (const GlossRecord& r : glosses_) out.push_back({view(r.name), r.motion_count});
  return out;
}

std::size_t GlossIndex::query_any(std::span<const std::string_view> glosses, PartFilter filter,
                                  std::span<MotionId> out) const {
  assert(glosses.size() <= kMaxQueryGlosses);
  std::array<std::uint32_t, kMaxQueryGlosses> seen{};
  std::size_t seen_count = 0, count = 0;
  for (std::string_view name : glosses) {
    const auto g = find_gloss(name);
    if (!g || std::find(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(seen_count), *g) !=
                  seen.begin() + static_cast<std::ptrdiff_t>(seen_count))
      continue;
    seen[seen_count++] = *g;
    for (const MotionId& m : motions_of(*g)) {
      if (!filter.accepts(m.parts)) continue;
      if (count < out.size()) out[count] = m;
      ++count;
    }
  }
  return count;
}

namespace {

// Enumerates AND matches anchored at one instance (see query_all): position `anchor` holds the
// instance whose start `t` is the common range's first frame; every other position takes an
// instance of the same sequence containing t, starting strictly before t when it comes before the
// anchor (so that each match has exactly one anchor).
struct AndSearch {
  std::span<const std::span<const MotionId>> lists;
  PartFilter filter;
  std::span<MotionId> out;
  std::size_t anchor = 0;
  std::uint32_t sequence = 0, t = 0;
  std::array<const MotionId*, kMaxQueryGlosses> chosen{};
  std::size_t matches = 0;

  void extend(std::size_t k) {
    const std::size_t n = lists.size();
    if (k == n) {
      if ((matches + 1) * n <= out.size())
        for (std::size_t i = 0; i < n; ++i) out[matches * n + i] = *chosen[i];
      ++matches;
      return;
    }
    if (k == anchor) return extend(k + 1);
    const std::span<const MotionId> list = lists[k];
    // First instance of the anchor's sequence (lists are sorted by sequence, then frame_in).
    auto it = std::partition_point(list.begin(), list.end(),
                                   [this](const MotionId& m) { return m.sequence < sequence; });
    for (; it != list.end() && it->sequence == sequence && it->frame_in <= t; ++it) {
      const MotionId& m = *it;
      if (t >= m.frame_out || (k < anchor && m.frame_in == t) || !filter.accepts(m.parts)) continue;
      // Positions before k and the anchor are chosen already; a match uses distinct instances.
      bool reused = chosen[anchor] == &m;
      for (std::size_t i = 0; i < k; ++i) reused = reused || chosen[i] == &m;
      if (reused) continue;
      chosen[k] = &m;
      extend(k + 1);
    }
  }
};

}  // namespace

std::size_t GlossIndex::query_all(std::span<const std::string_view> glosses, PartFilter filter,
                                  std::span<MotionId> out) const {
  const std::size_t n = glosses.size();
  assert(n <= kMaxQueryGlosses);
  if (n == 0) return 0;
  std::array<std::span<const MotionId>, kMaxQueryGlosses> lists{};
  for (std::size_t k = 0; k < n; ++k) {
    lists[k] = find(glosses[k]);
    if (lists[k].empty()) return 0;
  }
  AndSearch search{std::span<const std::span<const MotionId>>(lists.data(), n), filter, out};
  for (std::size_t a = 0; a < n; ++a) {
    search.anchor = a;
    for (const MotionId& c : lists[a]) {
      if (!filter.accepts(c.parts)) continue;
      search.sequence = c.sequence;
      search.t = c.frame_in;
      search.chosen[a] = &c;
      search.extend(0);
    }
  }
  return search.matches;
}

std::vector<MotionId> GlossIndex::any_of(std::span<const std::string_view> glosses, PartFilter filter) const {
  std::vector<MotionId> out(query_any(glosses, filter, {}));
  query_any(glosses, filter, out);
  return out;
}

std::vector<MotionId> GlossIndex::all_of(std::span<const std::string_view> glosses, PartFilter filter) const {
  std::vector<MotionId> out(query_all(glosses, filter, {}) * glosses.size());
  query_all(glosses, filter, out);
  return out;
}

}  // namespace signcom::index
