// EAF annotations -> semantic index entries on a take's BVH frame grid.

#include <cmath>
#include <map>
#include <string>

#include "signcom/corpus/corpus.h"

namespace signcom::corpus {
namespace {

// A gloss annotation turned into an entry, with what field attachment needs.
struct GlossSpan {
  const std::string* tier;
  std::int64_t start_ms, end_ms;
  std::size_t entry;
};

std::string tier_list(const import::EafFile& eaf) {
  std::string s;
  for (const auto& t : eaf.tiers) s += (s.empty() ? "'" : ", '") + t.id + "'";
  return s.empty() ? "none" : s;
}

// "[a, b)", appended piecewise (g++ 12 at -O3 warns falsely on chains of operator+ here, PR 105329).
std::string frames_text(std::int64_t a, std::int64_t b) {
  std::string s("[");
  s.append(std::to_string(a)).append(", ").append(std::to_string(b)).append(")");
  return s;
}

std::string ann_where(std::string_view source, const import::EafAnnotation& a) {
  return std::string(source) + " (annotation " + a.id + ")";
}

}  // namespace

Result<std::vector<index::IndexEntry>> index_entries(const import::EafFile& eaf, std::string_view eaf_source,
                                                     const Manifest& manifest, std::uint32_t sequence,
                                                     double eaf_offset, double frame_time,
                                                     std::uint32_t frame_count,
                                                     std::vector<Error>& warnings) {
  std::vector<index::IndexEntry> entries;
  std::vector<GlossSpan> spans;
  // (tier id, annotation id) of gloss annotations -> entry; annotation id -> (tier, annotation).
  std::map<std::string, std::size_t, std::less<>> gloss_entry_by_ann;
  std::map<std::string_view, std::pair<const import::EafTier*, const import::EafAnnotation*>> by_id;
  for (const auto& t : eaf.tiers)
    for (const auto& a : t.annotations) by_id.emplace(a.id, std::pair{&t, &a});

  for (const GlossTierSpec& spec : manifest.gloss_tiers) {
    const import::EafTier* tier = eaf.find_tier(spec.tier);
    if (!tier)
      return fail(ErrorCode::not_found, std::string(eaf_source),
                  "no tier '" + spec.tier + "' (named at " + manifest.where(spec.at) + "), tiers are " +
                      tier_list(eaf));
    for (const import::EafAnnotation& a : tier->annotations) {
      if (a.value.empty()) {
        warnings.push_back({ErrorCode::bad_value, ann_where(eaf_source, a),
                            "empty gloss on tier '" + spec.tier + "', skipped"});
        continue;
      }
      const double t_in = static_cast<double>(a.start_ms) / 1000.0 + eaf_offset;
      const double t_out = static_cast<double>(a.end_ms) / 1000.0 + eaf_offset;
      const auto f_in = static_cast<std::int64_t>(std::llround(t_in / frame_time));
      auto f_out = static_cast<std::int64_t>(std::llround(t_out / frame_time));
      if (f_out <= f_in) f_out = f_in + 1;
      const std::string range = frames_text(f_in, f_out);
      const auto n = static_cast<std::int64_t>(frame_count);
      if (f_out <= 0 || f_in >= n)
        return fail(ErrorCode::out_of_bounds, ann_where(eaf_source, a),
                    "gloss '" + a.value + "' on tier '" + spec.tier + "' covers frames " + range +
                        ", outside the take's frames " + frames_text(0, n));
      if (f_in < 0 || f_out > n)
        warnings.push_back({ErrorCode::out_of_bounds, ann_where(eaf_source, a),
                            "gloss '" + a.value + "' on tier '" + spec.tier + "' covers frames " + range +
                                ", clamped to the take's frames " + frames_text(0, n)});
      index::IndexEntry e;
      e.gloss = a.value;
      e.sequence = sequence;
      e.frame_in = static_cast<std::uint32_t>(std::max<std::int64_t>(f_in, 0));
      e.frame_out = static_cast<std::uint32_t>(std::min(f_out, n));
      e.parts = spec.parts;
      e.tier = spec.tier;
      gloss_entry_by_ann.emplace(a.id, entries.size());
      spans.push_back({&spec.tier, a.start_ms, a.end_ms, entries.size()});
      entries.push_back(std::move(e));
    }
  }

  auto is_gloss_tier = [&](std::string_view id) {
    for (const auto& g : manifest.gloss_tiers)
      if (g.tier == id) return true;
    return false;
  };

  for (const FieldTierSpec& spec : manifest.field_tiers) {
    const import::EafTier* tier = eaf.find_tier(spec.tier);
    if (!tier)
      return fail(ErrorCode::not_found, std::string(eaf_source),
                  "no tier '" + spec.tier + "' (named at " + manifest.where(spec.at) + "), tiers are " +
                      tier_list(eaf));
    // Without gloss_tier, a field tier under a gloss tier (PARENT_REF chain) attaches to that one.
    std::string target = spec.gloss_tier;
    for (const import::EafTier* p = tier; target.empty() && p && !p->parent.empty();) {
      if (is_gloss_tier(p->parent)) target = p->parent;
      const import::EafTier* next = eaf.find_tier(p->parent);
      p = next == p ? nullptr : next;
      if (p == tier) break;  // a cycle of PARENT_REF
    }
    for (const import::EafAnnotation& a : tier->annotations) {
      if (a.value.empty()) continue;
      bool attached = false;
      // First: the gloss annotation this one depends on through ANNOTATION_REF.
      const import::EafAnnotation* cur = &a;
      for (std::size_t depth = 0; cur && cur->is_ref && depth <= by_id.size(); ++depth) {
        const auto it = by_id.find(cur->ref);
        if (it == by_id.end()) break;
        const auto [ref_tier, ref_ann] = it->second;
        if (is_gloss_tier(ref_tier->id) && (target.empty() || ref_tier->id == target)) {
          if (const auto g = gloss_entry_by_ann.find(ref_ann->id); g != gloss_entry_by_ann.end()) {
            entries[g->second].fields.emplace_back(spec.field, a.value);
            attached = true;
          }
          break;
        }
        cur = ref_ann;
      }
      // Else: every gloss annotation of the target tier(s) it overlaps in time.
      if (!attached)
        for (const GlossSpan& s : spans) {
          if (!target.empty() && *s.tier != target) continue;
          if (std::max(s.start_ms, a.start_ms) < std::min(s.end_ms, a.end_ms)) {
            entries[s.entry].fields.emplace_back(spec.field, a.value);
            attached = true;
          }
        }
      if (!attached)
        warnings.push_back({ErrorCode::not_found, ann_where(eaf_source, a),
                            "field '" + spec.field + "' = '" + a.value + "' on tier '" + spec.tier +
                                "' belongs to no gloss annotation, dropped"});
    }
  }
  return entries;
}

}  // namespace signcom::corpus
