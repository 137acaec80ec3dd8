#pragma once
// Face training data: per take, face markers on the blendshape-weight frames, the weights, and the
// names of both. Read from a corpus (C3D markers + weights CSV per take) or made by tests.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/error.h"
#include "signcom/corpus/corpus.h"

namespace signcom::facetrain {

struct FaceTake {
  std::string name;
  std::uint32_t frames = 0;
  std::vector<glm::vec3> markers;   // frames x N, in FaceDataset::marker_names order
  std::vector<std::uint8_t> valid;  // frames x N
  std::vector<float> weights;       // frames x K, in FaceDataset::blendshape_names order
};

struct FaceDataset {
  std::vector<std::string> marker_names;
  std::uint32_t reference_marker = 0;
  std::vector<std::string> blendshape_names;
  std::vector<FaceTake> takes;
  std::size_t training_take = 0;  // index into takes: the take the model learns from
};

// A weights CSV: header "frame,time,<name>,..." ("frame" and "time" optional, in any position),
// then one row per frame. Frames are BVH frame numbers (the row index when there is no "frame"
// column).
struct WeightTable {
  std::vector<std::string> names;
  std::vector<std::uint32_t> frames;
  std::vector<float> weights;  // rows x names.size()
};
// Errors: syntax / bad_value with where = "<source>:line:column".
Result<WeightTable> parse_weights_csv(std::string_view text, std::string_view source);

// The takes of `corpus` that have face markers and a weights CSV. The markers of the training take
// (the take named `training_take`, or when that is empty the take named "face_training", else the
// first take with markers and weights) fix the marker order; the other takes' markers are matched
// by label (a missing label is invalid throughout). Marker frames are mapped onto the CSV's BVH
// frames with the take's marker_first_frame / marker_frame_step (linear interpolation, invalid
// where either neighbour is). Errors: not_found when no take has markers and weights (callers
// that want an empty result check has_face_training_data first), the reference marker missing,
// io / syntax for the CSV, mismatch when a take's CSV lacks a blendshape of the training take.
Result<FaceDataset> load_face_dataset(const corpus::Corpus& corpus, std::string_view training_take = {});

// True when some take of `corpus` has face markers and a weights CSV path.
bool has_face_training_data(const corpus::Corpus& corpus);

}  // namespace signcom::facetrain
