#pragma once
// The face model as one job of the frame: the frame's face markers (in the pack's marker order)
// in, the model's blendshape weights out, the idle layer's blink laid over the eyelids. No GL, no
// avatar: the renderer binds the weights to morph targets (render::FaceBinding), and a run without
// a display evaluates them too. Sized once by create(); run() allocates nothing and writes into a
// span the caller sized with blendshape_count().

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/error.h"
#include "signcom/face/face_evaluator.h"
#include "signcom/face/face_model.h"

namespace signcom::pack {
class PackReader;
}

namespace signcom::face {

// The names of the eyelid blendshapes that the idle blink closes (ARKit).
inline constexpr const char* kBlinkLeft = "eyeBlinkLeft";
inline constexpr const char* kBlinkRight = "eyeBlinkRight";

class FaceJob {
 public:
  // `model` evaluated on frames whose markers are labelled `marker_labels` (a frame's marker i is
  // the one named marker_labels[i]); a model marker absent from the labels counts as invalid in
  // every frame. Errors: those of validate_face_model.
  static Result<FaceJob> create(FaceModel model, std::span<const std::string> marker_labels);
  // The job of `pack`'s face section with the labels of its first sequence that has markers;
  // std::nullopt when the pack has no face section. Errors: those of parse_face_section and create.
  static Result<std::optional<FaceJob>> from_pack(const pack::PackReader& pack);

  // The names of the weights run() writes, in its order (the model's blendshapes, ARKit names).
  std::span<const std::string> blendshape_names() const { return evaluator_.model().blendshape_names; }
  std::size_t blendshape_count() const { return evaluator_.blendshape_count(); }
  // For each model marker, the index of the frame's marker that feeds it, or -1.
  std::span<const std::int32_t> marker_map() const { return marker_map_; }

  // Forgets the previous frame (a cut between sequences).
  void reset() { evaluator_.reset(); }

  // One frame. `markers` and `valid` in the labels' order given to create() (shorter spans leave
  // the markers past their end invalid; `valid` empty: every present marker valid); `blink` in
  // [0, 1] is the idle layer's eyelid closure, laid over the model's eyelid weights (their maximum);
  // `weights` must have blendshape_count() entries (asserted).
  ConditionStatus run(std::span<const glm::vec3> markers, std::span<const std::uint8_t> valid, float blink,
                      std::span<float> weights);

 private:
  FaceJob(FaceEvaluator evaluator, std::vector<std::int32_t> marker_map);

  FaceEvaluator evaluator_;
  std::vector<std::int32_t> marker_map_;  // model marker -> frame marker, or -1
  std::vector<glm::vec3> markers_;        // one frame in model order
  std::vector<std::uint8_t> valid_;
  std::int32_t blink_left_ = -1, blink_right_ = -1;  // into the weights, -1 when the model lacks them
};

}  // namespace signcom::face
