#pragma once
// The face model of a pack's face section: a sparse Gaussian process from conditioned face markers
// to blendshape weights (docs/face.md documents the blob byte by byte). dbtool writes it
// (signcom::facetrain), the player parses and evaluates it. Parsing is safe on arbitrary bytes:
// every size and offset is checked before use and errors name the byte offset.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::face {

// "SCFM" as the first four bytes of the blob.
inline constexpr std::uint8_t kFaceMagic[4] = {'S', 'C', 'F', 'M'};
inline constexpr std::uint32_t kFaceVersion = 1;
// Limits a parsed blob must respect (bounds what a hostile blob can make the parser allocate).
inline constexpr std::uint32_t kMaxFaceMarkers = 1024;
inline constexpr std::uint32_t kMaxBlendshapes = 1024;
inline constexpr std::uint32_t kMaxBasis = 65536;
inline constexpr std::size_t kMaxNameBytes = 255;

// Squared-exponential kernel k(a, b) = signal_variance * exp(-|a - b|^2 / (2 length_scale^2)) on
// normalised features; noise_variance is the observation noise the model was trained with.
struct KernelParams {
  float length_scale = 1.0f;
  float signal_variance = 1.0f;
  float noise_variance = 0.01f;
};

// How raw markers become features (docs/face.md, "Conditioning"). Distances are in the markers'
// unit (the corpus's C3D unit, millimetres for the sample corpus).
struct ConditioningParams {
  // A marker is exchanged with a neighbour when the exchanged pair's distance to the previous frame
  // is below swap_ratio times the unexchanged one.
  float swap_ratio = 0.5f;
  std::uint32_t swap_neighbours = 4;  // nearest template neighbours tested for an exchange, 0..16
};

struct FaceModel {
  std::vector<std::string> marker_names;      // N >= 2, unique, non-empty
  std::uint32_t reference_marker = 0;         // index into marker_names
  std::vector<std::string> blendshape_names;  // K >= 1, unique, non-empty
  // N x 3: the mean face in head space relative to the reference marker (template[reference] = 0),
  // the target of each frame's rigid fit.
  std::vector<float> marker_template;
  // N weights in [0, 1] of each marker in the rigid fit: high for markers that move little with
  // the expressions (forehead, nose), low for the jaw and lips, so that expressions do not tilt the
  // fitted head frame. The reference's weight is ignored.
  std::vector<float> fit_weights;
  ConditioningParams conditioning;
  // d = 3 (N - 1) features: the aligned markers without the reference, marker-major (x, y, z).
  std::vector<float> input_mean, input_scale;    // d each; feature = (raw - mean) / scale
  std::vector<float> output_mean, output_scale;  // K each; weight = mean + scale * prediction
  KernelParams kernel;
  std::uint32_t basis_count = 0;  // M
  std::vector<float> basis;       // M x d, row-major, normalised features
  std::vector<float> alpha;       // M x K, row-major
  // Empty, or (d + 1) x K row-major: the GP's linear mean function m(x) = [x, 1] W on normalised
  // features, so that weight = output_mean + output_scale * (k(x, BV) alpha + [x, 1] W).
  std::vector<float> linear;

  std::size_t feature_dim() const { return marker_names.empty() ? 0 : 3 * (marker_names.size() - 1); }
};

// Checks the sizes and values of `model` as parse_face_section does (bad_value naming the field).
Result<void> validate_face_model(const FaceModel& model);

// Parses a face section. Errors: bad_magic, bad_version, truncated (where "face section@byte N"
// names the offset of the field that does not fit), bad_value (a count over its limit, a
// non-finite or non-positive scale, a duplicate or empty name, a reference index out of range),
// mismatch (bytes left after the last field).
Result<FaceModel> parse_face_section(std::span<const std::byte> bytes);

}  // namespace signcom::face
