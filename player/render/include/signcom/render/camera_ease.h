#pragma once
// A camera moving from one view to another (CameraView: aim point and half height) over
// kCameraEaseSeconds with a smoothstep (3 s^2 - 2 s^3 of the elapsed share s): it leaves and
// reaches its views at rest, without a jump in speed. Timed by the frames' timeline times, so that a
// run on a simulated clock moves the same way every time. Pure: no GL; no allocation.

#include <optional>

#include <glm/vec3.hpp>

#include "signcom/render/renderer.h"

namespace signcom::render {

// How long a change of framing takes (RenderSink::set_camera, the socket's `set camera`).
inline constexpr double kCameraEaseSeconds = 0.4;

// 3 s^2 - 2 s^3 for s clamped to [0, 1].
float smoothstep01(float s);

class CameraEase {
 public:
  explicit CameraEase(double duration = kCameraEaseSeconds) : duration_(duration) {}

  // Starts a move from `from` (where the camera is now, possibly mid-move) to `to`. The move's
  // clock starts at the frame time advance() saw last: the next frame is already one frame
  // period into the move. Before any advance(), the first frame shows `from`.
  void start(const CameraView& from, const CameraView& to);
  // Called once per frame with its timeline time (seconds): the view of that frame while a move
  // is under way (its last frame, exactly `to`, included), std::nullopt when the camera stays
  // where it is. A time below the previous frame's is a new timeline, whose time 0 is the previous
  // frame: that frame is `time` after it.
  std::optional<CameraView> advance(double time);
  // Whether a move is under way (it ends at the first frame at or past its duration).
  bool moving() const { return moving_; }
  double elapsed() const { return elapsed_; }
  double duration() const { return duration_; }

 private:
  double duration_;
  CameraView from_, to_;
  double elapsed_ = 0.0;
  double last_time_ = 0.0;
  bool seen_frame_ = false;
  bool moving_ = false;
};

}  // namespace signcom::render
