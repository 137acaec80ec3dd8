#pragma once
// The planner (docs/planner.md): an Utterance -> a Plan (which recorded occurrence of each gloss,
// when, with which transitions) -> an anim::Timeline.
//
// Choice: among the occurrences of each gloss, the sequence that minimises the sum of the join
// costs over the whole utterance (min_cost_path, Viterbi), where a join costs the RMS distance of
// the feature joints' positions plus kVelocityWeight x the RMS distance of their velocities between
// the end of one sign and the start of the next, on the hands concerned (the right hand; the left
// too when either sign is two-handed). Timing: citation-form holds are trimmed (occurrences.h);
// transitions last kTransitionBase + (wrist travel) / kTransitionSpeed, within
// [kTransitionMin, kTransitionMax].

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/anim/timeline.h"
#include "signcom/core/error.h"
#include "signcom/index/gloss_index.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/plan/occurrences.h"
#include "signcom/plan/utterance.h"

namespace signcom::plan {

inline constexpr double kVelocityWeight = 0.05;   // seconds: cm/s of velocity mismatch -> cm of cost
inline constexpr double kTransitionBase = 0.08;   // seconds
inline constexpr double kTransitionSpeed = 80.0;  // cm/s of wrist travel
inline constexpr double kTransitionMin = 0.12;    // seconds
inline constexpr double kTransitionMax = 0.45;
inline constexpr double kFromRest = 0.35;    // seconds from the idle pose into the first sign
inline constexpr double kToRest = 0.45;      // and from the last sign back to it
inline constexpr double kDamagedCost = 1e6;  // an occurrence whose features could not be decoded

struct PlanOptions {
  // Spell glosses the corpus lacks from the letter signs (A-Z) instead of refusing them.
  bool fingerspell = false;
  // Only occurrences recorded in this sequence are candidates (tests: reproduce a take).
  std::optional<std::uint32_t> only_sequence;
  // Choose each sign's first candidate instead of optimising (for comparisons).
  bool greedy_first = false;
};

// One sign of the plan.
struct PlannedSign {
  std::string gloss;                       // the gloss played (the letter for a spelled word)
  std::uint32_t request = 0;               // index into Utterance::signs
  bool fingerspelled = false;              // a letter of a spelled word
  const Occurrence* occurrence = nullptr;  // into the planner's OccurrenceTable
  bool reverse = false;  // played backwards (the request's reverse, flipped for a recorded-reversed take)
  double speed = 1.0;
  std::uint32_t repeat = 1;
  double trim_in = 0.0;  // source seconds removed at the recorded start and end
  double trim_out = 0.0;
  std::optional<glm::vec3> location;
  double start = 0.0;          // seconds: first trimmed frame shown at full weight
  double end = 0.0;            // seconds: last trimmed frame reached
  double transition_in = 0.0;  // seconds of transition before `start` (from rest for the first sign)
  double pause_before = 0.0;   // seconds of hold before that transition
  double join_cost = 0.0;      // cost of the join with the previous sign (0 for the first)
};

// A non-manual layer laid over signs: the face and head of a recorded occurrence stretched over
// [start, end] (question brows over a `?` clause, negation over a reversed sign), or a keyframed
// head shake when the corpus has no negation face.
struct NonManual {
  enum class Kind : std::uint8_t { question, negation } kind = Kind::question;
  const Occurrence* occurrence = nullptr;  // null: keyframed head shake
  double start = 0.0;
  double end = 0.0;
};

struct Plan {
  std::vector<PlannedSign> signs;
  std::vector<NonManual> nonmanuals;
  std::vector<std::string> fingerspelled;  // words spelled because the corpus lacks them
  double total_cost = 0.0;                 // sum of the join costs
  double duration = 0.0;                   // end of the last sign + kToRest
};

struct PlannerConfig {
  // Base pose of the idle controller (and neutral face markers): frame `rest_frame` of sequence
  // `rest_sequence`.
  std::uint32_t rest_sequence = 0;
  std::uint32_t rest_frame = 0;
  std::uint64_t idle_seed = 1;
};

class Planner {
 public:
  // Parses the pack's index and builds the occurrence table (decoding the pack once). Errors: the
  // index's (GlossIndex::parse). Fragments that fail to decode are reported in warnings(), except
  // records damaged at open (PackReader::damaged_fragments(), for the caller to report).
  static Result<Planner> create(const pack::PackReader& pack, PlannerConfig config = {});

  const index::GlossIndex& index() const { return index_; }
  const OccurrenceTable& occurrences() const { return table_; }
  const pack::PackReader& pack() const { return *pack_; }
  std::span<const std::string> warnings() const { return table_.warnings(); }
  // Timeline options with the rest pose and neutral markers of the configured rest frame.
  anim::TimelineOptions timeline_options() const;
  // Generated gaze in the timelines built from here on (TimelineOptions::gaze_enabled; default on).
  void set_gaze(bool on) { gaze_ = on; }

  // Plans `utterance`. Errors (where = the sign's `where`, or "signs[i]"): not_found for a gloss the
  // corpus lacks ("unknown gloss 'X'", or a letter missing for spelling), bad_value for a modifier
  // out of range or no candidate left by only_sequence.
  Result<Plan> plan(const Utterance& utterance, const PlanOptions& options = {}) const;

  // The join cost between the end of `a` and the start of `b`, played as given.
  double join_cost(const Occurrence& a, bool a_reverse, const Occurrence& b, bool b_reverse) const;
  // Seconds of transition from `a` to `b` (from the wrists' travel).
  double transition_duration(const Occurrence& a, bool a_reverse, const Occurrence& b, bool b_reverse) const;

  // The timeline of `plan`: an idle controller on all parts underneath (lowest priority), per sign a
  // playback controller on its manual parts (the tiers' parts, and the left hand at rest for a
  // one-handed sign) and one on Spine, Head and Face, each with a held-first-frame controller
  // fading in over the transition and a fade out over the next one; non-manual layers above; an IK
  // controller for a sign with a location. Errors: those of Timeline::add_controller (a bug).
  Result<anim::Timeline> build_timeline(const Plan& plan) const;

 private:
  Planner() = default;
  const pack::PackReader* pack_ = nullptr;
  PlannerConfig config_;
  bool gaze_ = true;
  // The rest pose (local) and face markers at the configured rest frame, decoded at create().
  std::vector<glm::quat> rest_rotations_;
  std::vector<glm::vec3> rest_translations_;
  std::vector<glm::vec3> rest_markers_;
  index::GlossIndex index_;
  OccurrenceTable table_;
};

}  // namespace signcom::plan
