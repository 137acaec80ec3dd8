#pragma once
// Where each frame's pose goes: the FrameSink (the renderer plugs in here; --display none has the
// NullSink). Called on the frame thread only.

#include <cstdint>
#include <span>
#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/core/error.h"

namespace signcom::app {

// One frame's output: the composed local pose, face markers and eyelid closure. Views into the
// loop's buffers, valid during present() only.
struct FrameOutput {
  std::uint64_t index = 0;
  double time = 0.0;  // seconds on the timeline
  std::span<const glm::quat> rotations;
  std::span<const glm::vec3> translations;
  std::span<const glm::vec3> markers;
  std::span<const std::uint8_t> marker_valid;
  float blink = 0.0f;
  // The face model's blendshape weights for this frame (face::FaceJob, in the order of its
  // blendshape names), the idle layer's blink already applied; empty when the pack has no face model.
  std::span<const float> face_weights;
  // CLOCK_MONOTONIC nanoseconds read just before the timeline was evaluated for this frame (the
  // latency probe's "first frame sampled", docs/latency.md).
  std::int64_t sampled_ns = 0;
  // Latency probe mode: the sink draws the marker patch (--marker-rect) lit in this frame, and dark
  // in every other frame, so that a photodiode or a camera on the patch sees the transition.
  bool marker = false;
};

// When the frame presented last reached the display, on CLOCK_MONOTONIC (the latency probe's
// "present"). `ns` 0: the sink does not know (the caller then reads the clock after present()).
struct PresentStamp {
  std::int64_t ns = 0;
  bool page_flip = false;  // a page-flip event's time (kms), else the return from the swap
  int frames_behind = 0;   // the stamp belongs to the frame presented this many calls before
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Shows the frame (face model, skinning, draw, swap for a renderer). Must not allocate after its
  // first call and should return within the frame period.
  virtual void present(const FrameOutput& frame) = 0;
  // The present time of the last present() call (see PresentStamp); none by default.
  virtual PresentStamp last_present() const { return {}; }
  // Moves the view to a camera preset (director::kCameraPresets) with the sink's ease; a sink that
  // shows nothing accepts every preset and does nothing.
  virtual Result<void> set_camera(std::string_view preset) {
    (void)preset;
    return {};
  }
};

// --display none: motion only.
class NullSink final : public FrameSink {
 public:
  void present(const FrameOutput&) override { ++frames_; }
  std::uint64_t frames() const { return frames_; }

 private:
  std::uint64_t frames_ = 0;
};

}  // namespace signcom::app
