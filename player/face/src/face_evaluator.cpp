// Per-frame face evaluation (see face_evaluator.h).

#include "signcom/face/face_evaluator.h"

#include <algorithm>
#include <cassert>
#include <map>

namespace signcom::face {

FaceEvaluator::FaceEvaluator(FaceModel model, std::size_t morph_count)
    : model_(std::move(model)),
      conditioner_(model_),
      gp_(model_.basis, model_.alpha, model_.basis_count, model_.feature_dim(),
          model_.blendshape_names.size(), model_.kernel),
      morph_count_(morph_count) {
  const std::size_t d = model_.feature_dim(), k = model_.blendshape_names.size();
  inv_scale_.resize(d);
  for (std::size_t j = 0; j < d; ++j) inv_scale_[j] = 1.0f / model_.input_scale[j];
  features_.resize(d);
  normalised_.resize(d);
  scratch_.resize(gp_.scratch_size());
  raw_.resize(k);
  weights_.resize(k);
}

Result<FaceEvaluator> FaceEvaluator::create(FaceModel model, std::span<const std::string> morph_targets) {
  if (auto r = validate_face_model(model); !r) return std::unexpected(r.error());
  std::map<std::string, std::int32_t, std::less<>> by_name;
  for (std::size_t i = 0; i < morph_targets.size(); ++i)
    by_name.emplace(morph_targets[i], static_cast<std::int32_t>(i));
  FaceEvaluator e(std::move(model), morph_targets.size());
  for (const std::string& b : e.model_.blendshape_names) {
    const auto it = by_name.find(b);
    e.morph_index_.push_back(it == by_name.end() ? -1 : it->second);
    if (it == by_name.end()) e.missing_.push_back(b);
  }
  return e;
}

std::vector<std::int32_t> FaceEvaluator::marker_map(std::span<const std::string> labels) const {
  std::vector<std::int32_t> out;
  for (const std::string& m : model_.marker_names) {
    const auto it = std::find(labels.begin(), labels.end(), m);
    out.push_back(it == labels.end() ? -1 : static_cast<std::int32_t>(it - labels.begin()));
  }
  return out;
}

void FaceEvaluator::predict_features(std::span<const float> features, std::span<float> weights) {
  const std::size_t d = model_.feature_dim(), k = model_.blendshape_names.size();
  assert(features.size() == d && weights.size() == k);
  for (std::size_t j = 0; j < d; ++j) normalised_[j] = (features[j] - model_.input_mean[j]) * inv_scale_[j];
  gp_.predict(normalised_, scratch_, raw_);
  if (!model_.linear.empty()) linear_accumulate(normalised_, model_.linear, k, raw_);
  for (std::size_t q = 0; q < k; ++q)
    weights[q] = std::clamp(model_.output_mean[q] + model_.output_scale[q] * raw_[q], 0.0f, 1.0f);
}

ConditionStatus FaceEvaluator::evaluate_blendshapes(std::span<const glm::vec3> markers,
                                                    std::span<const std::uint8_t> valid,
                                                    std::span<float> weights) {
  const ConditionStatus st = conditioner_.condition(markers, valid, features_);
  predict_features(features_, weights);
  return st;
}

ConditionStatus FaceEvaluator::evaluate(std::span<const glm::vec3> markers,
                                        std::span<const std::uint8_t> valid, std::span<float> morph_weights) {
  assert(morph_weights.size() == morph_count_);
  const ConditionStatus st = evaluate_blendshapes(markers, valid, weights_);
  for (std::size_t q = 0; q < weights_.size(); ++q)
    if (morph_index_[q] >= 0) morph_weights[static_cast<std::size_t>(morph_index_[q])] = weights_[q];
  return st;
}

}  // namespace signcom::face
