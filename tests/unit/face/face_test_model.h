#pragma once
// Hand-made face models for the face library's tests: the rig's 43 marker sites (mm) as the
// template, a random basis and weights.

#include <random>
#include <string>

#include "signcom/face/face_model.h"
#include "signcom/synth/face_rig.h"

namespace signcom::test {

inline face::FaceModel random_face_model(std::size_t m, std::size_t k, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  face::FaceModel fm;
  const auto sites = synth::face_marker_sites();
  const glm::vec3 ref = sites[0].neutral;
  for (const synth::FaceMarkerSite& s : sites) {
    fm.marker_names.emplace_back(s.name);
    const glm::vec3 p = (s.neutral - ref) * 10.0f;
    fm.marker_template.insert(fm.marker_template.end(), {p.x, p.y, p.z});
  }
  fm.reference_marker = 0;
  fm.fit_weights.assign(fm.marker_names.size(), 1.0f);
  const auto names = synth::arkit_blendshape_names();
  for (std::size_t i = 0; i < k; ++i) fm.blendshape_names.emplace_back(names[i]);
  const std::size_t d = fm.feature_dim();
  fm.input_mean.assign(fm.marker_template.begin() + 3, fm.marker_template.end());
  fm.input_scale.assign(d, 4.0f);
  fm.output_mean.assign(k, 0.3f);
  fm.output_scale.assign(k, 0.2f);
  fm.kernel = {std::sqrt(static_cast<float>(d)) * 0.7f, 1.0f, 0.01f};
  fm.basis_count = static_cast<std::uint32_t>(m);
  for (std::size_t i = 0; i < m * d; ++i) fm.basis.push_back(g(rng) * 0.7f);
  for (std::size_t i = 0; i < m * k; ++i) fm.alpha.push_back(g(rng) * 0.3f);
  return fm;
}

}  // namespace signcom::test
