#pragma once
// What a controller is: the description the script parser and the planner write into a Timeline.
// A controller drives a sub-skeleton (a PartMask) from its start time for its duration, with a fade
// in at the start and a fade out before the end, an overall weight and per-joint weights.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/anim/idle_job.h"
#include "signcom/anim/keyframe_job.h"
#include "signcom/anim/playback.h"
#include "signcom/core/body_part.h"

namespace signcom::anim {

enum class FadeCurve : std::uint8_t {
  linear,  // weight grows linearly over the fade
  smooth,  // 3u^2 - 2u^3: zero slope at both ends of the fade
};

// Fade weight at `t` of a controller active over [start, end] with the given fades (in [0, 1]).
// 0 outside [start, end]; fades longer than half the active time are shortened to meet in the middle.
float fade_weight(double t, double start, double end, double fade_in, double fade_out, FadeCurve curve);

// Key poses: rotations of a few joints at times relative to the controller's start.
struct JointRotation {
  std::uint16_t joint = 0;
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
};
struct KeyPose {
  double time = 0.0;
  std::vector<JointRotation> joints;
};
struct KeyframeParams {
  KeyInterp interp = KeyInterp::slerp;
  // Strictly increasing times. A joint missing from a key takes its value from the nearest earlier
  // key that has it (else the nearest later one); joints in no key keep weight 0.
  std::vector<KeyPose> keys;
};

enum class Side : std::uint8_t { right, left };

// Two-bone IK of an arm (Arm - ForeArm - Hand joints of `side`) toward `target`, a model-space
// position (the skeleton's units, e.g. cm in signing space: x toward the signer's left, y up, z
// forward). Applied after the blend tree, on the blended pose, with the controller's fade weight.
struct IkParams {
  Side side = Side::right;
  glm::vec3 target{0.0f};
  // Direction the elbow bends toward; nullopt: down, out to the side and a little back.
  std::optional<glm::vec3> pole;
};

// Idle motion over a base pose: the rest pose, or frame `base->frame_in` of recorded motion.
struct IdleControl {
  IdleParams params;
  std::optional<MotionRef> base;
};

using ControllerParams = std::variant<PlaybackParams, KeyframeParams, IkParams, IdleControl>;

inline constexpr double kForever = std::numeric_limits<double>::infinity();

struct ControllerSpec {
  std::string label;      // for errors, plans and debugging ("AMI#0"); may be empty
  PartMask parts = 0;     // sub-skeleton driven; Face drives markers only
  double start = 0.0;     // seconds on the timeline
  double duration = 0.0;  // active seconds; 0: natural (playback: play_length, keyframes: last
                          // key, IK and idle: kForever)
  double fade_in = 0.0;   // seconds
  double fade_out = 0.0;  // seconds before the end
  FadeCurve curve = FadeCurve::smooth;
  float weight = 1.0f;          // overall, in [0, 1]
  std::optional<int> priority;  // higher first; nullopt: default_priority(parts)
  // Per-joint weights in [0, 1] replacing the mask's 1 for the joints named (inside the mask).
  std::vector<std::pair<std::uint16_t, float>> joint_weights;
  ControllerParams params;
};

// A node that blends its children (controllers and blenders) by Algorithm 1 and enters its parent as
// one layer.
struct BlenderSpec {
  std::string label;
  int priority = 0;     // among its siblings, higher first
  float weight = 1.0f;  // scales the layer it forms in its parent, in [0, 1]
};

}  // namespace signcom::anim
