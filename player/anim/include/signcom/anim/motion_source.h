#pragma once
// Where playback controllers get recorded motion. The streamer (player/stream) implements it over a
// pack with a bounded pool of decoded fragments; tests implement it over a Motion in memory.
// The frame thread calls sample(); it never blocks: data that is not decoded yet is an underrun.

#include <cstdint>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/body_part.h"

namespace signcom::anim {

// A local pose of the whole skeleton (caller-owned): one rotation and one translation per joint.
struct PoseView {
  std::span<glm::quat> rotations;
  std::span<glm::vec3> translations;
};

class MotionSource {
 public:
  virtual ~MotionSource() = default;

  // Frames and rate of sequence `sequence` (0 frames when it does not exist).
  virtual std::uint32_t frame_count(std::uint32_t sequence) const = 0;
  virtual double frame_rate(std::uint32_t sequence) const = 0;

  // Writes the local rotations (and the translations of joints with animated translation) of the
  // joints of `parts` at fractional frame `frame` of `sequence` into `out`: quaternion slerp between
  // the two nearest frames, across fragment boundaries; `frame` is clamped to [0, frame_count - 1].
  // Joints outside `parts` are left untouched. Returns false (an underrun: `out` untouched for the
  // parts whose data is missing) when a fragment needed is not decoded yet. Never blocks.
  virtual bool sample(std::uint32_t sequence, double frame, PartMask parts, const PoseView& out) = 0;

  // Face markers of `sequence` at fractional frame `frame`: positions and validity, one per marker of
  // the sequence (out.size() must equal its marker count). False on underrun or when the sequence has
  // no markers.
  virtual bool sample_markers(std::uint32_t sequence, double frame, std::span<glm::vec3> out,
                              std::span<std::uint8_t> valid) = 0;

  // Tells the source which frames will be needed soon, so that it can read and decode them ahead of
  // the playhead. Cheap and non-blocking; may be called every frame.
  virtual void prefetch(std::uint32_t sequence, std::uint32_t frame_in, std::uint32_t frame_out,
                        PartMask parts) = 0;
};

}  // namespace signcom::anim
