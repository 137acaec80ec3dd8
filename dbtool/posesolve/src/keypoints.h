#pragma once
// Private to the solver: the keypoints it uses, taken out of a pose-format file into signer space,
// with their validity, then filtered and resampled (docs/pose-import.md, "Keypoints").

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/error.h"
#include "signcom/import/pose.h"
#include "signcom/posesolve/solver.h"

namespace signcom::posesolve::detail {

// Body points, in this order, then 21 points per hand (left, right), then the face points.
enum BodyPoint : std::uint32_t { kLS, kRS, kLE, kRE, kLW, kRW, kLH, kRH, kNose, kLEar, kREar, kBodyPoints };
inline constexpr std::uint32_t kHandPoints = 21;
inline constexpr std::uint32_t kLeftHand = kBodyPoints;
inline constexpr std::uint32_t kRightHand = kBodyPoints + kHandPoints;
inline constexpr std::uint32_t kFirstFace = kBodyPoints + 2 * kHandPoints;
// Face-mesh points the head frame is built from (present in the 468/478 mesh and the 128 set).
inline constexpr std::array<std::uint16_t, 6> kHeadFramePoints{33, 133, 362, 263, 152, 10};

struct Keypoints {
  std::uint32_t frames = 0;
  std::uint32_t per_frame = 0;              // kFirstFace + face_indices.size()
  double rate = 0.0;                        // frames per second
  std::vector<glm::vec3> points;            // frames x per_frame, signer space
  std::vector<std::uint8_t> ok;             // frames x per_frame
  std::vector<std::uint16_t> face_indices;  // canonical mesh index of each face point
  bool world_body = false;   // body from POSE_WORLD_LANDMARKS (metres): the file has no image landmarks
  bool world_depth = false;  // body depth from POSE_WORLD_LANDMARKS, x and y from the image
  bool has_face = false;
  float body_depth_scale = 0.0f, hand_depth_scale = 0.0f;  // z multipliers chosen (image components)

  const glm::vec3& at(std::uint32_t f, std::uint32_t k) const {
    return points[std::size_t{f} * per_frame + k];
  }
  bool valid(std::uint32_t f, std::uint32_t k) const { return ok[std::size_t{f} * per_frame + k] != 0; }
  // Slot of face-mesh index `mesh` among the face points, or -1.
  int face_slot(std::uint16_t mesh) const;
};

// Takes person `person` out of `pose`: the body from POSE_LANDMARKS (x, -y) with its depth from
// POSE_WORLD_LANDMARKS where present (metres scaled to the picture by the shoulders' width), else
// from its own z times the depth scale that keeps the arm bones' lengths most constant; then the arms
// lifted (lift_arms). A file with only world landmarks: those (x / width, y / height, z: metres).
// Hands and face: (x, -y, -z * depth scale), the hands' scale estimated like the body's.
Result<Keypoints> extract(const import::PoseFile& pose, std::uint32_t person, float min_confidence,
                          std::string_view source);

// Sets the depth of each arm bone (shoulder-elbow, elbow-wrist) from its length in the file, so that
// it keeps the picture's x and y and the estimated depth's sign (image bodies only).
void lift_arms(Keypoints& k);

// Marks as missing the frames of a hand whose bones are far from their median lengths in the file.
void reject_implausible_hands(Keypoints& k);

// One-Euro filter on every point along time (restarting after each gap); `scale` per point group
// (body, hands, face) normalises speeds.
void one_euro(Keypoints& k, const OneEuroParams& p, float body_scale, float hand_scale, float face_scale);

// Catmull-Rom resampling to `rate`; a point is valid at t when both source frames around t are.
Keypoints resample(const Keypoints& k, double rate);

}  // namespace signcom::posesolve::detail
