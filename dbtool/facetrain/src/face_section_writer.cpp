// The face section writer (docs/face.md): the inverse of face::parse_face_section.

#include <bit>
#include <cassert>

#include "signcom/facetrain/face_train.h"

namespace signcom::facetrain {
namespace {

void put_u32(std::vector<std::byte>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xFFu));
}
void put_f32(std::vector<std::byte>& out, float v) {
  put_u32(out, std::bit_cast<std::uint32_t>(v));
}
void put_floats(std::vector<std::byte>& out, const std::vector<float>& v) {
  for (float x : v) put_f32(out, x);
}
void put_name(std::vector<std::byte>& out, const std::string& s) {
  assert(!s.empty() && s.size() <= face::kMaxNameBytes);
  out.push_back(static_cast<std::byte>(s.size()));
  for (char c : s) out.push_back(static_cast<std::byte>(c));
}

}  // namespace

std::vector<std::byte> write_face_section(const face::FaceModel& m) {
  assert(face::validate_face_model(m).has_value());
  std::vector<std::byte> out;
  for (std::uint8_t c : face::kFaceMagic) out.push_back(static_cast<std::byte>(c));
  put_u32(out, face::kFaceVersion);
  put_u32(out, static_cast<std::uint32_t>(m.marker_names.size()));
  put_u32(out, m.reference_marker);
  put_u32(out, static_cast<std::uint32_t>(m.blendshape_names.size()));
  put_u32(out, static_cast<std::uint32_t>(m.feature_dim()));
  put_u32(out, m.basis_count);
  put_f32(out, m.kernel.length_scale);
  put_f32(out, m.kernel.signal_variance);
  put_f32(out, m.kernel.noise_variance);
  put_f32(out, m.conditioning.swap_ratio);
  put_u32(out, m.conditioning.swap_neighbours);
  put_u32(out, m.linear.empty() ? 0u : static_cast<std::uint32_t>(m.feature_dim() + 1));
  for (const std::string& s : m.marker_names) put_name(out, s);
  for (const std::string& s : m.blendshape_names) put_name(out, s);
  put_floats(out, m.marker_template);
  put_floats(out, m.fit_weights);
  put_floats(out, m.input_mean);
  put_floats(out, m.input_scale);
  put_floats(out, m.output_mean);
  put_floats(out, m.output_scale);
  put_floats(out, m.basis);
  put_floats(out, m.alpha);
  put_floats(out, m.linear);
  return out;
}

}  // namespace signcom::facetrain
