#pragma once
// Idle motion as a job: breathing on the spine, small weight shifts on the hips, a slow drift of the
// head and eye blinks, over a base pose. Deterministic: the same seed and time give the same pose.

#include <cstdint>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace signcom::anim {

struct IdleParams {
  std::uint64_t seed = 1;
  float breath_degrees = 1.0f;   // spine flexion amplitude, spread over the spine joints
  float breath_period = 4.0f;    // seconds per breath
  float sway_cm = 0.6f;          // hips side shift amplitude
  float sway_degrees = 0.8f;     // hips roll and yaw amplitude
  float sway_period = 6.0f;      // seconds between noise knots
  float head_degrees = 1.2f;     // head drift amplitude
  float blink_interval = 4.0f;   // mean seconds between blinks (one blink per interval)
  float blink_duration = 0.15f;  // seconds from open through closed to open
};

// Eyelid closure in [0, 1] at time t (0 open, 1 closed): one blink per interval, placed by the seed.
float idle_blink(const IdleParams& params, double t);

// Seeded smooth value noise in [-1, 1] with knots at the integers (C1, deterministic).
float idle_noise(std::uint64_t seed, double x);

struct IdleJob {
  const IdleParams* params = nullptr;
  double time = 0.0;
  // Joints that breathe (the spine, root to top), the hips (root) joint and the head joint (-1: none).
  std::span<const std::uint16_t> spine_joints;
  int hips = -1;
  int head = -1;
  // Read and written: the base pose, on which the idle offsets are composed.
  std::span<glm::quat> rotations;
  std::span<glm::vec3> translations;
  // Scales every offset, in [0, 1]: 1 the full idle motion, 0 leaves the base pose untouched.
  float amount = 1.0f;

  bool Validate() const;
  bool Run() const;
};

}  // namespace signcom::anim
