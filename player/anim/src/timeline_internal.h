#pragma once
// The Timeline's node records (private to signcom::anim).

#include <cstdint>
#include <vector>

#include "signcom/anim/timeline.h"

namespace signcom::anim {

// A child of a blender: a controller or a blender, with its ordering keys.
struct TimelineChild {
  bool blender = false;
  std::uint32_t index = 0;
  int priority = 0;
  double start = 0.0;
  std::uint32_t order = 0;  // insertion order over all nodes
  double end = 0.0;         // a controller's end: outside [start, end] it takes no weight
};

// A playback controller's time window, for the prefetch scan (kept apart from the records so that the
// scan over a long story's controllers reads one small array).
struct Timeline::PlaybackWindow {
  double start = 0.0, end = 0.0;
  std::uint32_t controller = 0;
};

struct Timeline::Node {
  BlenderSpec spec;
  BlenderId parent = 0;
  std::uint32_t order = 0;
  std::vector<TimelineChild> children;
  // Accumulation (prepare()).
  std::vector<glm::quat> rot;
  std::vector<glm::vec3> trans;
  std::vector<float> acc, rem;
  std::vector<glm::vec3> mpos;
  std::vector<float> macc, mrem;
};

struct Timeline::Ctrl {
  ControllerSpec spec;
  BlenderId parent = 0;
  std::uint32_t order = 0;
  int priority = 0;
  double start = 0.0, end = 0.0;
  std::vector<float> joint_weights;  // mask x per-joint weights, one per joint
  // joint_weights on the joints gaze's look-ahead reads, 0 elsewhere (sized by prepare() with gaze).
  std::vector<float> lookahead_weights;
  // The controller's own pose (playback, keyframes, idle): the last good sample is kept here.
  std::vector<glm::quat> rot;
  std::vector<glm::vec3> trans;
  std::vector<glm::vec3> mpos;
  std::vector<std::uint8_t> mvalid;
  bool has_pose = false, has_markers = false;
  // Idle base pose, sampled once.
  std::vector<glm::quat> base_rot;
  std::vector<glm::vec3> base_trans;
  bool has_base = false;
  // Keyframes, dense: key k, joint i at k * key_joints.size() + i.
  std::vector<double> key_times;
  std::vector<glm::quat> key_rot;
  std::vector<std::uint16_t> key_joints;
  // IK chain.
  int shoulder = -1, elbow = -1, wrist = -1;
};

}  // namespace signcom::anim
