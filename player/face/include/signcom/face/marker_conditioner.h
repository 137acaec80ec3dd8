#pragma once
// Turns one frame of raw face markers into the face model's features, the same way in training
// (dbtool) and on the device (docs/face.md, "Conditioning"):
//  1. positions relative to the reference marker (upper nose); when the reference is missing, its
//     position comes from a rigid fit (rotation + translation) of the remaining markers;
//  2. head rotation removed by a weighted rigid fit (Horn's quaternion method) of the valid markers
//     to the model's template face (weights: the model's fit_weights);
//  3. swapped labels fixed by nearest-neighbour continuity: a marker and one of its nearest template
//     neighbours are exchanged when the exchanged pair lies much closer to the previous frame; a
//     marker whose neighbour is missing takes the neighbour's label when it lies much closer to the
//     neighbour's previous place (it is then the missing one). From the second frame after a reset
//     on: the first frame's labels are trusted;
//  4. missing markers filled with their previous conditioned position (head space, so they follow
//     the head), the template's on the first frame; with fewer than 3 valid markers besides the
//     reference the whole previous frame is held.
// Sized at construction; condition() allocates nothing.

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/face/face_model.h"

namespace signcom::face {

struct ConditionStatus {
  std::uint32_t filled = 0;       // missing markers filled from the previous frame (or template)
  std::uint32_t swaps_fixed = 0;  // marker pairs exchanged back
  bool reference_fitted = false;  // the reference was missing and came from the rigid fit
  bool held = false;              // too few markers: the previous frame was repeated
};

class MarkerConditioner {
 public:
  // `marker_template`: N x 3, relative to the reference (template[reference] == 0);
  // `fit_weights`: N rigid-fit weights (empty: all 1).
  MarkerConditioner(std::span<const float> marker_template, std::span<const float> fit_weights,
                    std::uint32_t reference, ConditioningParams params);
  explicit MarkerConditioner(const FaceModel& model)
      : MarkerConditioner(model.marker_template, model.fit_weights, model.reference_marker,
                          model.conditioning) {}

  std::size_t marker_count() const { return template_.size(); }
  std::size_t feature_dim() const { return 3 * (template_.size() - 1); }

  // Forgets the previous frame (call at a cut between sequences).
  void reset();

  // `markers`: N positions in model order; `valid`: N flags (empty: all valid); `features`: d
  // outputs, the aligned markers without the reference, marker-major, not normalised.
  // Sizes are programming errors (asserted).
  ConditionStatus condition(std::span<const glm::vec3> markers, std::span<const std::uint8_t> valid,
                            std::span<float> features);

 private:
  std::vector<glm::vec3> template_;
  std::vector<float> weights_;
  std::uint32_t reference_;
  ConditioningParams params_;
  std::vector<std::uint32_t> neighbours_;  // N x swap_neighbours
  std::vector<glm::vec3> previous_, relative_, aligned_;
  std::vector<std::uint8_t> valid_, swapped_;
  bool has_previous_ = false;
};

// The rotation (unit quaternion w, x, y, z) minimising sum_i w_i |R p_i - q_i|^2 (Horn 1987), from
// the cross-covariance S = sum_i w_i p_i q_i^T given row-major. Exposed for tests.
void horn_rotation(const double s[9], double quat_wxyz[4]);

}  // namespace signcom::face
