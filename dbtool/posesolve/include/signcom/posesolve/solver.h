#pragma once
// Pose solver: MediaPipe Holistic keypoints (a pose-format file) to the corpus skeleton's local joint
// rotations, frame by frame (docs/pose-import.md).
//
// The steps, in order: the keypoints are taken into signer space (X the signer's left, Y up, Z
// toward the camera, the skeleton's axes); a One-Euro filter smooths each point at the source rate;
// Catmull-Rom interpolation resamples them to the output rate; then every output frame is solved on
// its own: the chest frame from the shoulders (and hips), the head from the face, each arm by
// two-bone IK to the signer's wrist scaled by arm length with the signer's elbow as the pole, the
// wrist from the palm frame (wrist, index, middle and pinky knuckles), every finger joint as the
// swing that points its bone along the signer's, within documented joint limits. A chain whose
// points are missing eases to its rest pose and back over `ease_seconds`, and its frames are
// flagged. Face landmarks become the pack's 43 face markers (face_marker_table()).
//
// The skeleton must follow docs/corpus.md's conventions: bind pose with identity local rotations,
// T-pose, palms down, X the signer's left, Y up, Z forward, joint names Hips .. RightHandPinky3.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/error.h"
#include "signcom/core/motion.h"
#include "signcom/import/pose.h"

namespace signcom::posesolve {

// One-Euro filter (Casiez et al., CHI 2012) on every keypoint coordinate: the cutoff frequency
// grows with the point's speed, fc = min_cutoff + beta * |speed|, speed in signer shoulder widths
// per second (body) or hand lengths per second (hands, face: face widths).
struct OneEuroParams {
  float min_cutoff_hz = 4.0f;
  float beta = 1.0f;
  float derivative_cutoff_hz = 1.0f;
};

// Neutral position of one face marker in the Head joint's frame, in skeleton units: the face the
// signer's expression changes are laid onto (the corpus passes the face rig the pack was trained on).
struct FaceNeutral {
  std::string name;
  glm::vec3 position{0.0f};
};

struct SolveOptions {
  double rate = 100.0;             // output frames per second (the corpus rate)
  float units_per_metre = 100.0f;  // skeleton units (cm: 100); markers are written in millimetres
  float ease_seconds = 0.25f;      // a missing chain eases to rest and back over this long
  // Body points below this are missing (MediaPipe visibility). Low: Holistic still places an elbow
  // below the frame edge (visibility about 0.3) well enough to aim the arm.
  float min_confidence = 0.05f;
  bool filter = true;
  OneEuroParams one_euro;
  float forearm_twist_share = 1.0f;       // of the wrist's twist about the forearm, carried by ForeArm
  std::vector<FaceNeutral> face_neutral;  // empty: no face markers are made
  std::uint32_t person = 0;
};

// Per-frame flags: which chains were missing (eased to rest) in that output frame.
enum FrameFlag : std::uint8_t {
  kLeftArmMissing = 1u << 0,
  kRightArmMissing = 1u << 1,
  kLeftHandMissing = 1u << 2,
  kRightHandMissing = 1u << 3,
  kFaceMissing = 1u << 4,
  kEased = 1u << 5,  // some chain is between its rest pose and the solved pose
};

struct ErrorStats {
  double median = 0.0, p95 = 0.0, max = 0.0;
  std::uint32_t count = 0;
};

// Fit through the solver's own forward kinematics against the raw (unfiltered, resampled) source
// keypoints, over the frames where the chain was fully solved: bone-direction angles in degrees and
// fingertip position error as a fraction of the hand's length (source scaled to the skeleton's hand).
struct FitReport {
  ErrorStats upper_arm, forearm, palm, phalanx;  // degrees
  ErrorStats fingertip;                          // fraction of hand length
  std::uint32_t frames = 0;
  std::uint32_t flagged_frames = 0;
  // Phalanges solved (the fit's phalanx bones x frames with the hand seen), and those where the signer's bone
  // lay 12 degrees or more beyond the joint's limits (clamped there): the estimator's impossible bends.
  std::uint64_t finger_joints = 0;
  std::uint64_t finger_joints_at_limit = 0;
};

struct SolvedPose {
  Motion motion;                          // on the given skeleton at options.rate
  std::optional<MarkerSet> face;          // world millimetres, one frame per motion frame
  std::vector<std::uint8_t> frame_flags;  // FrameFlag bits per motion frame
  FitReport fit;
  std::vector<Error> warnings;  // accepted but worth telling (a hand never seen, no face)
};

// Errors: not_found naming `source` when the file has no shoulders or no hand points in any frame;
// mismatch when the skeleton lacks the joints the solver drives (named); bad_value for a person index
// the file does not have.
Result<SolvedPose> solve_pose(const import::PoseFile& pose, const Skeleton& skeleton,
                              const SolveOptions& options, std::string_view source);

// The face-marker table: each of the 43 markers from the mean of MediaPipe canonical face-mesh
// landmarks (`primary`, as in the 468/478-point mesh), or, where the file holds a reduced set (the
// 128-point set of pose-format's reduce_holistic), from `fallback`. A marker with neither present
// moves rigidly with the head (no expression change).
struct FaceMarkerSource {
  std::string_view marker;
  std::span<const std::uint16_t> primary;
  std::span<const std::uint16_t> fallback;
};
std::span<const FaceMarkerSource> face_marker_table();

}  // namespace signcom::posesolve
