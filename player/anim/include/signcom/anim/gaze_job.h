#pragma once
// Generated gaze (paper 4.5, after Gibet et al.): the eyes are not recorded; their targets follow the
// neck. Where the neck's model-space angular speed stays under a threshold for a while the head has
// settled: the eyes fixate what the head points at (the dominant hand when it is in front of the face,
// else the point straight ahead at the viewer's distance) and, while the neck stays still, glance now
// and then at the viewer (the camera along +Z from the eyes). While the neck moves, the eyes point
// where the head will point `lead` seconds later. Decisions are taken on the neck `lead` seconds ahead
// of the playhead, so saccades (minimum-jerk, a few tens of ms) start before the neck moves or settles.
//
// Model space: Y up, the rest pose facing +Z (the signer's left is +X). Angles are degrees.
// Deterministic: the same parameters and the same sequence of calls give the same gaze.

#include <cstdint>
#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace signcom::anim {

struct GazeParams {
  std::uint64_t seed = 1;
  float still_threshold_dps = 25.0f;  // neck (Head joint, model space) speed under which it is still
  float min_still = 0.15f;            // seconds of stillness ahead that make a fixation
  float lead = 0.08f;                 // seconds the eyes lead the neck
  float saccade_duration = 0.04f;     // seconds per saccade (minimum-jerk profile)
  float glance_probability = 0.35f;   // chance of a glance at each check while fixating
  float glance_interval = 1.2f;       // mean seconds between glance checks
  float glance_duration = 0.6f;       // seconds a glance at the viewer holds
  float viewer_distance = 150.0f;     // skeleton units (cm) from the eyes to the camera along +Z
  float yaw_limit = 30.0f;            // eye rotation limits relative to the head, degrees
  float pitch_limit = 20.0f;
  float hand_cone = 25.0f;     // the dominant hand is a target within this angle of the head's
                               // forward direction, degrees
  bool right_dominant = true;  // dominant hand: RightHand (else LeftHand)
  float sample_rate = 30.0f;   // neck samples per second taken ahead of the playhead
};

// True when every field is finite and in range (times and distances > 0, probability in [0, 1],
// limits in (0, 90)).
bool gaze_params_valid(const GazeParams& p);

enum class GazeMode : std::uint8_t {
  follow,  // the neck moves: the eyes point where the head will point
  fixate,  // the neck is still: the eyes hold a target
  glance,  // the neck is still: the eyes look at the viewer for a while
};

// What the gaze is doing (read-only, for the player and tests).
struct GazeState {
  GazeMode mode = GazeMode::follow;
  std::uint32_t fixations = 0;   // fixations started since the last reset
  std::uint32_t glances = 0;     // glances started since the last reset
  double saccade_start = -1e30;  // playhead time of the last saccade's start
  bool hand_target = false;      // the current fixation is on the dominant hand
  glm::vec3 target{0.0f};        // model-space point the eyes aim at this frame
};

// Model-space rotation and position of `joint` from a local pose, walking its parent chain (parents
// first: parents[0] == -1, parents[i] < i). False when the joint or the spans are out of range.
bool joint_to_model(std::span<const std::int16_t> parents, std::span<const glm::quat> local_rotations,
                    std::span<const glm::vec3> local_translations, int joint, glm::quat& rotation,
                    glm::vec3& position);

// The gaze decisions over time. Fed with head samples taken horizon() seconds ahead of the playhead
// (at most one per 1 / sample_rate seconds), it returns the gaze point at the playhead.
class GazeTracker {
 public:
  // Sizes the sample history for `params` (allocates) and resets. `params` must be valid.
  void prepare(const GazeParams& params);
  // Forgets the samples and the state; keeps the history's storage.
  void reset();

  const GazeParams& params() const { return params_; }
  // How far ahead of the playhead samples are taken: lead + min_still.
  double horizon() const {
    return static_cast<double>(params_.lead) + static_cast<double>(params_.min_still);
  }
  double sample_step() const { return 1.0 / static_cast<double>(params_.sample_rate); }
  bool empty() const { return size_ == 0; }
  // Time of the newest sample (empty(): -infinity).
  double newest_time() const;

  // Adds the head at `time` (after the newest sample's time): `frame`, the head's model rotation
  // relative to its rest model rotation; `eye_center`, the point between the eyes; `hand`, the
  // dominant hand's position (model space). The oldest sample goes when the history is full.
  void push(double time, const glm::quat& frame, const glm::vec3& eye_center, const glm::vec3& hand);

  // Takes the decisions due at playhead `t` (on the samples at t + lead and later) and returns the
  // gaze point at `t`. Nothing allocates. Before any push() it returns the origin.
  glm::vec3 update(double t);

  const GazeState& state() const { return state_; }

 private:
  struct Sample {
    double time = 0.0;
    glm::quat frame{1, 0, 0, 0};
    glm::vec3 eye_center{0.0f}, hand{0.0f};
    float speed = 0.0f;  // degrees per second over (previous sample, this one]
  };
  const Sample& sample(std::size_t i) const { return ring_[(first_ + i) % ring_.size()]; }
  glm::vec3 point(double t, const glm::vec3& follow) const;
  void saccade(double t, const glm::vec3& from, bool follow, const glm::vec3& to);

  GazeParams params_;
  std::vector<Sample> ring_;
  std::size_t first_ = 0, size_ = 0;
  GazeState state_;
  glm::vec3 from_{0.0f}, to_{0.0f}, fixation_{0.0f};
  bool to_follow_ = true;
  double next_check_ = 0.0, glance_end_ = 0.0;
  std::uint32_t checks_ = 0;
};

// Aims one eye at a model-space point, within the limits, as a job.
struct EyeAimJob {
  // The head's model rotation now and in the rest pose; the eye's rest local rotation (its parent is
  // the head) and its model-space position now.
  glm::quat head_model{1, 0, 0, 0};
  glm::quat head_rest_model{1, 0, 0, 0};
  glm::quat eye_rest_local{1, 0, 0, 0};
  glm::vec3 eye_position{0.0f};
  glm::vec3 target{0.0f, 0.0f, 100.0f};
  float yaw_limit = 30.0f;    // degrees, about the head's up axis (positive: toward the signer's left)
  float pitch_limit = 20.0f;  // degrees, about the head's side axis (positive: up)

  // Out: the eye's local rotation. Optional outs: the yaw and pitch applied (degrees).
  glm::quat* eye_local = nullptr;
  float* yaw = nullptr;
  float* pitch = nullptr;

  // True when eye_local is set and the limits are in (0, 90).
  bool Validate() const;
  // A target at the eye itself leaves the eye straight ahead.
  bool Run() const;
};

}  // namespace signcom::anim
