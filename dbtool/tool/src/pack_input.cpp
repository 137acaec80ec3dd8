#include "pack_input.h"

#include <cmath>

#include "signcom/facetrain/face_train.h"

namespace signcom::tool {

double millimetres_per_unit(std::string_view unit) {
  if (unit == "mm") return 1.0;
  if (unit == "m") return 1000.0;
  return 10.0;  // "cm"
}

MarkerSet markers_on_motion_grid(const corpus::Take& take) {
  MarkerSet out;
  if (!take.markers) return out;
  const MarkerSet& src = *take.markers;
  const std::size_t n = take.face_markers.size();
  out.rate = 1.0 / take.motion.frame_time;
  out.frame_count = take.motion.frame_count;
  for (std::uint32_t m : take.face_markers) out.labels.push_back(src.labels[m]);
  out.positions.assign(std::size_t{out.frame_count} * n, glm::vec3(0.0f));
  out.valid.assign(std::size_t{out.frame_count} * n, 0);
  const std::size_t src_markers = src.marker_count();
  for (std::uint32_t f = 0; f < out.frame_count; ++f) {
    const double k = (f - take.marker_first_frame) / take.marker_frame_step;
    if (!(k >= 0.0) || k > static_cast<double>(src.frame_count) - 1.0) continue;
    const auto k0 = static_cast<std::uint32_t>(std::floor(k));
    const std::uint32_t k1 = std::min(k0 + 1, src.frame_count - 1);
    const auto t = static_cast<float>(k - k0);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t a = std::size_t{k0} * src_markers + take.face_markers[i];
      const std::size_t b = std::size_t{k1} * src_markers + take.face_markers[i];
      const bool need_b = t > 0.0f;
      if (!src.valid[a] || (need_b && !src.valid[b])) continue;
      const std::size_t o = std::size_t{f} * n + i;
      out.positions[o] = need_b ? glm::mix(src.positions[a], src.positions[b], t) : src.positions[a];
      out.valid[o] = 1;
    }
  }
  return out;
}

Result<PreparedPack> prepare_pack(const corpus::Corpus& corpus, const QuantisationOverrides& overrides) {
  PreparedPack p;
  const corpus::Quantisation& q = corpus.manifest.quantisation;
  p.input.skeleton = corpus.skeleton;
  p.input.unit = corpus.manifest.unit;
  p.input.codec.rotation_bits = overrides.rot_bits.value_or(q.rot_bits);
  p.input.codec.position_bits = overrides.pos_bits.value_or(q.pos_bits);
  p.input.fragment_frames = static_cast<std::uint32_t>(overrides.fragment_frames.value_or(q.fragment_frames));
  if (overrides.format_version)
    p.input.format_version = static_cast<std::uint32_t>(*overrides.format_version);
  // Face markers on a grid of 0.1 mm (CodecOptions::marker_step is in the markers' unit); with
  // takes in different units, the finest.
  double marker_mm = 0.0;
  for (const corpus::Take& take : corpus.takes)
    if (take.markers && !take.face_markers.empty())
      marker_mm = marker_mm == 0.0 ? take.marker_mm_per_unit : std::max(marker_mm, take.marker_mm_per_unit);
  if (marker_mm > 0.0) p.input.codec.marker_step = static_cast<float>(0.1 / marker_mm);

  index::GlossIndexBuilder builder;
  for (const index::IndexEntry& e : corpus.entries) builder.add(e);
  auto blob = builder.serialise();
  if (!blob) return std::unexpected(blob.error());
  p.input.index_section = std::move(*blob);

  // The face model, trained on the take that holds both markers and blendshape weights (none: the
  // pack's face section stays empty and the player drives no morph targets from markers).
  auto face = facetrain::train_face_section(corpus, facetrain::FaceTrainOptions{});
  if (!face) return std::unexpected(face.error());
  p.input.face_section = std::move(*face);

  // Reserve first: SequenceInput keeps pointers into p.face.
  p.face.reserve(corpus.takes.size());
  for (const corpus::Take& take : corpus.takes) {
    packer::SequenceInput s;
    s.name = take.name;
    s.motion = &take.motion;
    if (take.markers && !take.face_markers.empty()) {
      p.face.push_back(markers_on_motion_grid(take));
      s.face = &p.face.back();
    }
    p.input.sequences.push_back(std::move(s));
  }
  return p;
}

}  // namespace signcom::tool
