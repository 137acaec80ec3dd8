#pragma once
// pose-format (.pose) reader: header versions 0.1 and 0.2 as written by the pose-format project
// (sign-language-processing/pose, docs/specs): dimensions, components (name, point format, point
// names, limbs, colours), then the body: fps, frame and people counts, float32 coordinates and float32
// confidences. MediaPipe Holistic files hold the components POSE_LANDMARKS, FACE_LANDMARKS,
// LEFT_HAND_LANDMARKS, RIGHT_HAND_LANDMARKS and optionally POSE_WORLD_LANDMARKS.
//
// Coordinates are as stored: pose-format's MediaPipe writer multiplies x by the image width and y by
// the height and keeps z as MediaPipe gives it (normalised by the image width), so callers that want
// isotropic 3D multiply z by `width` (docs/pose-import.md). Safe on untrusted input: every count and
// size is checked against the bytes left before anything is allocated.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/error.h"

namespace signcom::import {

struct PoseLimb {
  std::uint16_t from = 0, to = 0;  // point indices within the component
};

struct PoseColor {
  std::uint16_t r = 0, g = 0, b = 0;
};

struct PoseComponent {
  std::string name;                 // "POSE_LANDMARKS", "RIGHT_HAND_LANDMARKS", ...
  std::string format;               // "XYZC" or "XYC": coordinate letters then the confidence 'C'
  std::vector<std::string> points;  // point names ("WRIST", "THUMB_CMC", ... or "0", "7", ...)
  std::vector<PoseLimb> limbs;
  std::vector<PoseColor> colors;
  std::uint32_t first_point = 0;  // index of its first point among the frame's points
};

struct PoseFile {
  float version = 0.0f;  // as stored (0.1f or 0.2f)
  std::uint16_t width = 0, height = 0, depth = 0;
  std::vector<PoseComponent> components;
  float fps = 0.0f;
  std::uint32_t frame_count = 0;
  std::uint32_t people_count = 0;
  std::uint32_t point_count = 0;  // sum of the components' points
  std::uint32_t dims = 0;         // coordinates per point (2 or 3), the same for every component
  // data[((f * people_count + p) * point_count + k) * dims + d]; confidence[(f * people_count + p) *
  // point_count + k]. A point pose-format stores as masked (confidence 0) keeps its stored value.
  std::vector<float> data;
  std::vector<float> confidence;

  // The component named `name`, or nullptr.
  const PoseComponent* find(std::string_view name) const;
  // Point k (index among all points) of person p in frame f; z = 0 when dims == 2.
  glm::vec3 point(std::uint32_t f, std::uint32_t p, std::uint32_t k) const;
  float point_confidence(std::uint32_t f, std::uint32_t p, std::uint32_t k) const;
};

// Errors: truncated (the bytes end before what the header announced), bad_version (a version other
// than 0.1 / 0.2), unsupported (a format string other than XYC / XYZC, components with different
// dimensions), bad_value (absurd counts, non-finite fps), each with where = "<source>@byte N".
Result<PoseFile> read_pose(std::span<const std::byte> bytes, std::string_view source);
Result<PoseFile> read_pose_file(const std::filesystem::path& path);

}  // namespace signcom::import
