// Planning: candidates, the dynamic programme over join costs, timing and non-manual layers.

#include "signcom/plan/planner.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "signcom/anim/playback.h"
#include "signcom/plan/min_cost_path.h"

namespace signcom::plan {
namespace {

// One sign to choose an occurrence for: a request, or one letter of a spelled word.
struct Slot {
  std::uint32_t request = 0;
  std::uint32_t gloss = 0;
  bool letter = false;
  bool first_letter = false;
  bool last_letter = false;
  std::vector<const Occurrence*> candidates;
};

bool has_word(std::string_view list, std::string_view word) {
  // `list` is words joined by '+' ("question+wh").
  std::size_t p = 0;
  while (p <= list.size()) {
    std::size_t q = list.find('+', p);
    if (q == std::string_view::npos) q = list.size();
    if (list.substr(p, q - p) == word) return true;
    p = q + 1;
  }
  return false;
}

std::string where_of(const SignRequest& r, std::size_t i) {
  return r.where.empty() ? "signs[" + std::to_string(i) + "]" : r.where;
}

double rms(std::span<const glm::vec3> a, std::span<const glm::vec3> b, float sa, float sb, std::size_t first,
           std::size_t last) {
  double s = 0.0;
  for (std::size_t k = first; k < last; ++k) {
    const glm::vec3 d = a[k] * sa - b[k] * sb;
    s += static_cast<double>(glm::dot(d, d));
  }
  return last > first ? std::sqrt(s / static_cast<double>(last - first)) : 0.0;
}

}  // namespace

Result<Planner> Planner::create(const pack::PackReader& pack, PlannerConfig config) {
  Planner p;
  p.pack_ = &pack;
  p.config_ = config;
  auto index = index::GlossIndex::parse(pack.index_section());
  if (!index) return std::unexpected(index.error());
  p.index_ = std::move(*index);
  auto table = OccurrenceTable::build(pack, p.index_);
  if (!table) return std::unexpected(table.error());
  p.table_ = std::move(*table);

  // The rest frame: rotations, translations and face markers.
  const Skeleton& sk = pack.skeleton();
  const std::size_t nj = sk.joint_count();
  p.rest_rotations_.assign(nj, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  p.rest_translations_ = sk.offsets;
  if (config.rest_sequence < pack.sequences().size()) {
    const auto& info = pack.sequences()[config.rest_sequence];
    const std::uint32_t f = std::min(config.rest_frame, info.frame_count > 0 ? info.frame_count - 1 : 0u);
    const auto max = pack.max_fragment_shape();
    std::vector<glm::quat> rot(max.rotations);
    std::vector<glm::vec3> trans(std::max(max.translations, max.markers));
    std::vector<std::uint8_t> valid(max.markers);
    for (int pi = 0; pi < kBodyPartCount; ++pi) {
      const auto part = static_cast<BodyPart>(pi);
      const auto fi = pack.fragment_index(config.rest_sequence, part, f);
      if (!fi) continue;
      pack::FragmentView v = pack.fragment_shape(*fi);
      v.rotations = std::span(rot).first(std::size_t{v.frame_count} * v.joint_count);
      v.translations = std::span(trans).first(std::size_t{v.frame_count} * v.translated_count);
      v.markers = std::span(trans).first(std::size_t{v.frame_count} * v.marker_count);
      v.marker_valid = std::span(valid).first(std::size_t{v.frame_count} * v.marker_count);
      if (part == BodyPart::Face) v.translations = {};
      if (!pack.decode_fragment(*fi, v)) continue;
      const std::size_t lf = f - pack.fragments()[*fi].first_frame;
      const auto joints = pack.part_joints(part);
      const auto translated = pack.part_translated_joints(part);
      for (std::size_t j = 0; j < joints.size() && j < v.joint_count; ++j)
        p.rest_rotations_[joints[j]] = rot[lf * v.joint_count + j];
      for (std::size_t t = 0; t < translated.size() && t < v.translated_count; ++t)
        p.rest_translations_[translated[t]] = trans[lf * v.translated_count + t];
      if (part == BodyPart::Face)
        p.rest_markers_.assign(trans.begin() + static_cast<std::ptrdiff_t>(lf * v.marker_count),
                               trans.begin() + static_cast<std::ptrdiff_t>((lf + 1) * v.marker_count));
    }
  }
  return p;
}

anim::TimelineOptions Planner::timeline_options() const {
  anim::TimelineOptions o;
  o.marker_count = rest_markers_.size();
  o.neutral_markers = rest_markers_;
  o.rest_rotations = rest_rotations_;
  o.rest_translations = rest_translations_;
  o.gaze_enabled = gaze_;
  return o;
}

double Planner::join_cost(const Occurrence& a, bool a_reverse, const Occurrence& b, bool b_reverse) const {
  if (!a.features_ok || !b.features_ok) return kDamagedCost;
  const Boundary ea = table_.boundary(a, true, a_reverse), sb = table_.boundary(b, false, b_reverse);
  const std::size_t last =
      a.two_handed() || b.two_handed() ? table_.feature_joints().size() : table_.right_count();
  const float va = ea.negate_velocity ? -1.0f : 1.0f, vb = sb.negate_velocity ? -1.0f : 1.0f;
  return rms(ea.position, sb.position, 1.0f, 1.0f, 0, last) +
         kVelocityWeight * rms(ea.velocity, sb.velocity, va, vb, 0, last);
}

double Planner::transition_duration(const Occurrence& a, bool a_reverse, const Occurrence& b,
                                    bool b_reverse) const {
  const Boundary ea = table_.boundary(a, true, a_reverse), sb = table_.boundary(b, false, b_reverse);
  double travel = glm::length(ea.position[table_.right_wrist()] - sb.position[table_.right_wrist()]);
  if (a.two_handed() || b.two_handed())
    travel = std::max<double>(
        travel, glm::length(ea.position[table_.left_wrist()] - sb.position[table_.left_wrist()]));
  return std::clamp(kTransitionBase + travel / kTransitionSpeed, kTransitionMin, kTransitionMax);
}

Result<Plan> Planner::plan(const Utterance& utterance, const PlanOptions& options) const {
  Plan plan;
  std::vector<Slot> slots;
  auto add_slot = [&](std::uint32_t request, std::string_view gloss, bool letter) -> bool {
    const auto g = index_.find_gloss(gloss);
    if (!g) return false;
    Slot s;
    s.request = request;
    s.gloss = *g;
    s.letter = letter;
    for (const Occurrence& o : table_.of_gloss(*g))
      if (!options.only_sequence || o.sequence == *options.only_sequence) s.candidates.push_back(&o);
    slots.push_back(std::move(s));
    return true;
  };
  for (std::uint32_t i = 0; i < utterance.signs.size(); ++i) {
    const SignRequest& r = utterance.signs[i];
    if (!(r.speed > 0.0) || !std::isfinite(r.speed) || r.repeat == 0)
      return fail(ErrorCode::bad_value, where_of(r, i),
                  "sign '" + r.gloss + "': speed must be > 0 and repeat >= 1");
    if (!r.spell && add_slot(i, r.gloss, false)) continue;
    if (!r.spell && !options.fingerspell)
      return fail(ErrorCode::not_found, where_of(r, i),
                  "unknown gloss '" + r.gloss + "' (fingerspelling is off)");
    const std::size_t first = slots.size();
    for (char c : r.gloss) {
      if (c < 'A' || c > 'Z') continue;  // digits, '-' and '_' are not spelled
      if (!add_slot(i, std::string_view(&c, 1), true))
        return fail(
            ErrorCode::not_found, where_of(r, i),
            "cannot spell '" + r.gloss + "': the corpus has no letter sign '" + std::string(1, c) + "'");
    }
    if (slots.size() == first)
      return fail(ErrorCode::not_found, where_of(r, i),
                  "unknown gloss '" + r.gloss + "' and no letter to spell it");
    slots[first].first_letter = true;
    slots.back().last_letter = true;
    plan.fingerspelled.push_back(r.gloss);
  }
  for (const Slot& s : slots)
    if (s.candidates.empty())
      return fail(ErrorCode::bad_value, where_of(utterance.signs[s.request], s.request),
                  "gloss '" + std::string(index_.gloss_name(s.gloss)) +
                      "' has no occurrence in the allowed sequence");

  auto reverse_of = [&](const Slot& s, const Occurrence& o) {
    const bool want = !s.letter && utterance.signs[s.request].reverse;
    return want != o.recorded_reversed;
  };
  // Unary cost: damaged occurrences are avoided; big/small prefer occurrences recorded so.
  std::vector<std::uint32_t> sizes;
  for (const Slot& s : slots)
    sizes.push_back(options.greedy_first ? 1u : static_cast<std::uint32_t>(s.candidates.size()));
  const PathResult path = min_cost_path(
      sizes,
      [&](std::size_t i, std::uint32_t c) {
        const Occurrence& o = *slots[i].candidates[c];
        double u = o.features_ok ? 0.0 : kDamagedCost;
        const SignSize size = utterance.signs[slots[i].request].size;
        if (size == SignSize::big && !has_word(o.face, "big")) u += 1.0;
        if (size == SignSize::small && !has_word(o.face, "small")) u += 1.0;
        return u;
      },
      [&](std::size_t i, std::uint32_t a, std::uint32_t b) {
        const Occurrence& oa = *slots[i - 1].candidates[a];
        const Occurrence& ob = *slots[i].candidates[b];
        return join_cost(oa, reverse_of(slots[i - 1], oa), ob, reverse_of(slots[i], ob));
      });

  // Timing, with repeats expanded into consecutive plays of the chosen occurrence.
  double t = 0.0;
  double pause = 0.0;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const Slot& s = slots[i];
    const SignRequest& r = utterance.signs[s.request];
    const Occurrence& o = *s.candidates[path.choice[i]];
    const double rate =
        pack_->sequences()[o.sequence].rate > 0.0 ? pack_->sequences()[o.sequence].rate : 100.0;
    double speed = s.letter ? 1.0 : r.speed;
    if (!s.letter && r.size == SignSize::big) speed *= 0.85;
    if (!s.letter && r.size == SignSize::small) speed *= 1.1;
    const std::uint32_t repeats = s.letter ? 1 : r.repeat;
    for (std::uint32_t k = 0; k < repeats; ++k) {
      PlannedSign p;
      p.gloss = std::string(index_.gloss_name(s.gloss));
      p.request = s.request;
      p.fingerspelled = s.letter;
      p.occurrence = &o;
      p.reverse = reverse_of(s, o);
      p.speed = speed;
      p.trim_in = o.trim_in / rate;
      p.trim_out = o.trim_out / rate;
      p.location = s.letter ? std::nullopt : r.location;
      anim::PlaybackParams pp;
      pp.motion = {o.sequence, o.frame_in, o.frame_out, rate, o.tier_parts};
      pp.speed = speed;
      pp.trim_in = p.trim_in;
      pp.trim_out = p.trim_out;
      const double length = anim::play_length(pp);
      if (plan.signs.empty()) {
        p.transition_in = kFromRest;
      } else {
        const PlannedSign& prev = plan.signs.back();
        p.join_cost = join_cost(*prev.occurrence, prev.reverse, o, p.reverse);
        p.transition_in =
            transition_duration(*prev.occurrence, prev.reverse, o, p.reverse) / std::min(1.0, speed);
        p.transition_in = std::min(p.transition_in, kTransitionMax / std::min(1.0, speed));
        p.pause_before = pause;
      }
      p.start = t + p.pause_before + p.transition_in;
      p.end = p.start + length;
      t = p.end;
      pause = 0.0;
      plan.total_cost += p.join_cost;
      plan.signs.push_back(std::move(p));
    }
    if (!s.letter || s.last_letter) pause = r.pause_after;
  }
  plan.duration = t + kToRest;

  // Non-manual layers. Question clauses: the face and head of a question occurrence (one of the
  // clause's own if it has one) stretched from the clause's first transition to its last sign's end.
  auto find_face = [&](std::string_view word, std::uint32_t req_first,
                       std::uint32_t req_end) -> const Occurrence* {
    for (const PlannedSign& p : plan.signs)
      if (p.request >= req_first && p.request < req_end && has_word(p.occurrence->face, word) &&
          p.occurrence->features_ok)
        return p.occurrence;
    const Occurrence* best = nullptr;
    for (const Occurrence& o : table_.all())
      if (o.features_ok && has_word(o.face, word) && (!best || o.frame_count() > best->frame_count()))
        best = &o;
    return best;
  };
  for (const Clause& c : utterance.clauses) {
    if (c.kind != ClauseKind::question) continue;
    double a = -1.0, b = -1.0;
    for (const PlannedSign& p : plan.signs) {
      if (p.request < c.first || p.request >= c.first + c.count) continue;
      if (a < 0.0) a = p.start - p.transition_in;
      b = p.end;
    }
    if (a < 0.0) continue;
    // A clause whose every sign was recorded with a question face carries it already.
    bool all_question = true;
    for (const PlannedSign& p : plan.signs)
      if (p.request >= c.first && p.request < c.first + c.count)
        all_question =
            all_question && (has_word(p.occurrence->face, "question") || has_word(p.occurrence->face, "wh"));
    if (all_question) continue;
    const Occurrence* q = find_face("question", c.first, c.first + c.count);
    if (!q) q = find_face("wh", c.first, c.first + c.count);
    if (q) plan.nonmanuals.push_back({NonManual::Kind::question, q, a, b});
  }
  for (const PlannedSign& p : plan.signs) {
    // A reversed sign whose occurrence was recorded with the negation face carries it already.
    if (p.fingerspelled || !utterance.signs[p.request].reverse || has_word(p.occurrence->face, "negation"))
      continue;
    const Occurrence* n = find_face("negation", 0, 0);
    plan.nonmanuals.push_back({NonManual::Kind::negation, n, p.start - 0.5 * p.transition_in, p.end});
  }
  return plan;
}

}  // namespace signcom::plan
