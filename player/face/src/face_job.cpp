// The face model as a job of the frame (see face_job.h).

#include "signcom/face/face_job.h"

#include <algorithm>
#include <cassert>

#include "signcom/pack/pack_reader.h"

namespace signcom::face {

FaceJob::FaceJob(FaceEvaluator evaluator, std::vector<std::int32_t> marker_map)
    : evaluator_(std::move(evaluator)), marker_map_(std::move(marker_map)) {
  markers_.assign(marker_map_.size(), glm::vec3(0.0f));
  valid_.assign(marker_map_.size(), 0);
  const auto names = blendshape_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == kBlinkLeft) blink_left_ = static_cast<std::int32_t>(i);
    if (names[i] == kBlinkRight) blink_right_ = static_cast<std::int32_t>(i);
  }
}

Result<FaceJob> FaceJob::create(FaceModel model, std::span<const std::string> marker_labels) {
  // The evaluator writes blendshape weights only: it is given no morph targets.
  auto evaluator = FaceEvaluator::create(std::move(model), {});
  if (!evaluator) return std::unexpected(evaluator.error());
  std::vector<std::int32_t> map = evaluator->marker_map(marker_labels);
  return FaceJob(std::move(*evaluator), std::move(map));
}

Result<std::optional<FaceJob>> FaceJob::from_pack(const pack::PackReader& pack) {
  const auto section = pack.face_section();
  if (section.empty()) return std::optional<FaceJob>{};
  auto model = parse_face_section(section);
  if (!model) return std::unexpected(model.error());
  std::span<const std::string> labels;
  for (const pack::SequenceInfo& seq : pack.sequences()) {
    if (!seq.marker_labels.empty()) {
      labels = seq.marker_labels;
      break;
    }
  }
  auto job = create(std::move(*model), labels);
  if (!job) return std::unexpected(job.error());
  return std::optional<FaceJob>(std::move(*job));
}

ConditionStatus FaceJob::run(std::span<const glm::vec3> markers, std::span<const std::uint8_t> valid,
                             float blink, std::span<float> weights) {
  assert(weights.size() == blendshape_count());
  for (std::size_t i = 0; i < marker_map_.size(); ++i) {
    const std::int32_t m = marker_map_[i];
    const auto at = static_cast<std::size_t>(m);
    const bool present = m >= 0 && at < markers.size();
    markers_[i] = present ? markers[at] : glm::vec3(0.0f);
    valid_[i] = present && (valid.empty() || (at < valid.size() && valid[at] != 0)) ? 1 : 0;
  }
  const ConditionStatus st = evaluator_.evaluate_blendshapes(markers_, valid_, weights);
  for (const std::int32_t b : {blink_left_, blink_right_}) {
    if (b >= 0) weights[static_cast<std::size_t>(b)] = std::max(weights[static_cast<std::size_t>(b)], blink);
  }
  return st;
}

}  // namespace signcom::face
