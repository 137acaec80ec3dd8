#pragma once
// Per-frame face evaluation on the device: composed face markers in, avatar morph-target weights
// out. w = output_mean + output_scale * (K(x, BV) alpha + [x, 1] W), clamped to [0, 1] (W, the
// linear mean, may be absent), written to the morph
// targets of the same name. Everything is sized by create(); the per-frame calls allocate nothing
// and their cost depends on M, d and K only, never on the corpus.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/error.h"
#include "signcom/face/face_model.h"
#include "signcom/face/gp_kernel.h"
#include "signcom/face/marker_conditioner.h"

namespace signcom::face {

class FaceEvaluator {
 public:
  // `morph_targets`: the avatar's morph-target names (any order; a name may be absent). Errors:
  // those of validate_face_model.
  static Result<FaceEvaluator> create(FaceModel model, std::span<const std::string> morph_targets);

  const FaceModel& model() const { return model_; }
  std::size_t marker_count() const { return model_.marker_names.size(); }
  std::size_t blendshape_count() const { return model_.blendshape_names.size(); }
  std::size_t morph_target_count() const { return morph_count_; }
  // The model's blendshape names that no morph target carries (their weights are dropped).
  const std::vector<std::string>& missing_in_avatar() const { return missing_; }
  // For each model blendshape, the morph target it drives, or -1.
  std::span<const std::int32_t> morph_index() const { return morph_index_; }
  // For each model marker, its index in `labels`, or -1 (a missing marker counts as invalid).
  std::vector<std::int32_t> marker_map(std::span<const std::string> labels) const;

  // Forgets the previous frame (a cut between sequences).
  void reset() { conditioner_.reset(); }

  // One frame: `markers` and `valid` (empty: all valid) in model marker order; `weights` gets the
  // K clamped blendshape weights in model order.
  ConditionStatus evaluate_blendshapes(std::span<const glm::vec3> markers,
                                       std::span<const std::uint8_t> valid, std::span<float> weights);
  // One frame written onto the avatar: `morph_weights` has morph_target_count() entries; targets
  // no blendshape drives keep their value.
  ConditionStatus evaluate(std::span<const glm::vec3> markers, std::span<const std::uint8_t> valid,
                           std::span<float> morph_weights);
  // The blendshape weights (clamped) of conditioned, not yet normalised features (d values).
  void predict_features(std::span<const float> features, std::span<float> weights);

 private:
  FaceEvaluator(FaceModel model, std::size_t morph_count);

  FaceModel model_;
  MarkerConditioner conditioner_;
  GpBasis gp_;
  std::size_t morph_count_ = 0;
  std::vector<std::int32_t> morph_index_;
  std::vector<std::string> missing_;
  std::vector<float> inv_scale_, features_, normalised_, scratch_, raw_, weights_;
};

}  // namespace signcom::face
