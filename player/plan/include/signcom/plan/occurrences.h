#pragma once
// The planner's candidates: recorded occurrences of each gloss, with boundary features computed
// once at load by decoding the pack (PackReader::decode_fragment): trimmed first and last frames
// (citation-form holds removed), and there the model-space positions and velocities of the arm and
// finger joints of both sides, root-relative (the hips' translation and rotation removed).

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/body_part.h"
#include "signcom/core/error.h"
#include "signcom/index/gloss_index.h"
#include "signcom/pack/pack_reader.h"

namespace signcom::plan {

inline constexpr PartMask kRightHandMask = part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers);
inline constexpr PartMask kLeftHandMask = part_bit(BodyPart::LeftUpper) | part_bit(BodyPart::LeftFingers);

// Hold detection: a frame is still when the fastest feature joint, its speed measured over
// kSpeedWindow frames either side, moves slower than max(kHoldSpeedFloor, kHoldSpeedFraction x the
// occurrence's peak speed); trims keep kHoldMargin still frames and never remove more than
// kMaxTrimFraction of the occurrence at either end.
inline constexpr std::uint32_t kSpeedWindow = 3;
inline constexpr float kHoldSpeedFloor = 3.0f;  // cm/s
inline constexpr float kHoldSpeedFraction = 0.12f;
inline constexpr std::uint32_t kHoldMargin = 2;
inline constexpr double kMaxTrimFraction = 0.3;

// One recorded occurrence of a gloss: the gloss's MotionIds of one sequence whose frame ranges
// overlap (a two-handed sign has one on the RH tier and one on the LH tier).
struct Occurrence {
  std::uint32_t gloss = 0;
  std::uint32_t sequence = 0;
  std::uint32_t frame_in = 0;  // union of the motions' ranges
  std::uint32_t frame_out = 0;
  PartMask tier_parts = 0;         // union of the motions' parts
  std::uint32_t instance = 0;      // position among the gloss's occurrences (sequence, frame order)
  std::uint32_t motion_first = 0;  // the motions: indices [motion_first, motion_first + motion_count)
  std::uint32_t motion_count = 0;  //   into GlossIndex::motions()
  bool recorded_reversed = false;  // the take signs it backwards (phonetic field ends in "reversed")
  std::string face;                // the `face` field ("question+wh"), empty when none
  std::uint32_t trim_in = 0;       // still frames at the start and at the end (holds)
  std::uint32_t trim_out = 0;
  float peak_speed = 0.0f;           // cm/s, fastest feature joint
  bool features_ok = false;          // false when a fragment it needs could not be decoded
  std::uint32_t feature_offset = 0;  // into OccurrenceTable's feature arrays (4 x feature_count)

  bool two_handed() const { return (tier_parts & kLeftHandMask) != 0; }
  std::uint32_t frame_count() const { return frame_out - frame_in; }
};

// Position and velocity of the feature joints at one end of an occurrence, as played (reverse play
// swaps the ends and negates the velocities).
struct Boundary {
  std::span<const glm::vec3> position;  // cm, root-relative model space
  std::span<const glm::vec3> velocity;  // cm/s, as played
  bool negate_velocity = false;
};

class OccurrenceTable {
 public:
  // Groups the index's motions into occurrences and computes their features, decoding every
  // sequence that has one. A fragment that fails to decode does not fail the build: its occurrences
  // get features_ok = false (the planner then avoids them) and a line in warnings(). Fragments whose
  // record the reader found damaged at open (any part, the face included) make their occurrences
  // features_ok = false too, without a warning: PackReader::damaged_fragments() lists them.
  static Result<OccurrenceTable> build(const pack::PackReader& pack, const index::GlossIndex& index);

  std::span<const Occurrence> all() const { return occurrences_; }
  // The occurrences of gloss g (index into the gloss table), in (sequence, frame) order.
  std::span<const Occurrence> of_gloss(std::uint32_t g) const;

  // Feature joints: the right side's (RightUpper, RightFingers) first, then the left side's.
  std::span<const std::uint16_t> feature_joints() const { return joints_; }
  std::uint32_t right_count() const { return right_count_; }
  // Index into feature_joints() of each side's wrist.
  std::uint32_t right_wrist() const { return right_wrist_; }
  std::uint32_t left_wrist() const { return left_wrist_; }

  // The start (at_end false) or end of `o` as played forward (reverse false) or backward.
  Boundary boundary(const Occurrence& o, bool at_end, bool reverse) const;

  std::span<const std::string> warnings() const { return warnings_; }

 private:
  std::vector<Occurrence> occurrences_;
  std::vector<std::uint32_t> gloss_first_;  // per gloss + 1: first occurrence
  std::vector<std::uint16_t> joints_;
  std::uint32_t right_count_ = 0, right_wrist_ = 0, left_wrist_ = 0;
  std::vector<glm::vec3> features_;  // per occurrence: first pos, first vel, last pos, last vel
  std::vector<std::string> warnings_;
};

}  // namespace signcom::plan
