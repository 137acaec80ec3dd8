#pragma once
// A MotionSource over Motions held in memory: for tests, tools and the planner's offline checks.
// Sequence i is the i-th Motion added. Underruns can be simulated per sequence.

#include <cstdint>
#include <vector>

#include "signcom/anim/motion_source.h"
#include "signcom/anim/skeleton_mask.h"
#include "signcom/core/motion.h"

namespace signcom::anim {

class MemoryMotionSource final : public MotionSource {
 public:
  MemoryMotionSource() = default;

  // Adds a sequence (its skeleton must have parts assigned) with optional face markers (same frame
  // count; empty labels for none). Returns its sequence number.
  std::uint32_t add(Motion motion, MarkerSet markers = {});
  std::size_t sequence_count() const { return sequences_.size(); }
  const Motion& motion(std::uint32_t sequence) const { return sequences_[sequence].motion; }

  // While set, sample() and sample_markers() of `sequence` fail as an underrun would.
  void set_unavailable(std::uint32_t sequence, bool unavailable);
  // Calls to prefetch() so far.
  std::uint64_t prefetch_calls() const { return prefetch_calls_; }

  std::uint32_t frame_count(std::uint32_t sequence) const override;
  double frame_rate(std::uint32_t sequence) const override;
  bool sample(std::uint32_t sequence, double frame, PartMask parts, const PoseView& out) override;
  bool sample_markers(std::uint32_t sequence, double frame, std::span<glm::vec3> out,
                      std::span<std::uint8_t> valid) override;
  void prefetch(std::uint32_t sequence, std::uint32_t frame_in, std::uint32_t frame_out,
                PartMask parts) override;

 private:
  struct Sequence {
    Motion motion;
    MarkerSet markers;
    SkeletonMasks masks;
    bool unavailable = false;
  };
  std::vector<Sequence> sequences_;
  std::uint64_t prefetch_calls_ = 0;
};

}  // namespace signcom::anim
