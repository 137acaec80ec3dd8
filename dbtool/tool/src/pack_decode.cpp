#include "pack_decode.h"

#include <algorithm>
#include <vector>

namespace signcom::tool {

Result<DecodedRange> decode_range(const pack::PackReader& reader, std::uint32_t sequence,
                                  std::uint32_t frame_in, std::uint32_t frame_out) {
  const pack::SequenceInfo& seq = reader.sequences()[sequence];
  frame_out = std::min(frame_out, seq.frame_count);
  frame_in = std::min(frame_in, frame_out);
  const std::uint32_t frames = frame_out - frame_in;

  DecodedRange out;
  Motion& m = out.motion;
  m.skeleton = reader.skeleton();
  m.frame_time = seq.rate > 0.0 ? 1.0 / seq.rate : 0.01;
  m.frame_count = frames;
  const std::size_t joints = m.joint_count();
  m.rotations.assign(std::size_t{frames} * joints, glm::quat(1, 0, 0, 0));
  m.translations.resize(std::size_t{frames} * joints);
  for (std::uint32_t f = 0; f < frames; ++f)
    std::copy(m.skeleton.offsets.begin(), m.skeleton.offsets.end(), m.translations.begin() + f * joints);
  m.animated_translation.assign(reader.animated_translation().begin(), reader.animated_translation().end());

  const std::size_t markers = seq.marker_labels.size();
  out.markers.labels.assign(seq.marker_labels.begin(), seq.marker_labels.end());
  out.markers.rate = seq.rate;
  out.markers.frame_count = markers ? frames : 0;
  out.markers.positions.assign(markers ? std::size_t{frames} * markers : 0, glm::vec3(0.0f));
  out.markers.valid.assign(out.markers.positions.size(), 0);

  pack::FragmentBuffers buffers;
  for (int p = 0; p < kBodyPartCount; ++p) {
    const auto part = static_cast<BodyPart>(p);
    const auto table = reader.fragments(sequence, part);
    const auto part_joints = reader.part_joints(part);
    const auto part_translated = reader.part_translated_joints(part);
    for (std::uint32_t k = 0; k < table.size(); ++k) {
      const pack::FragmentInfo& fi = table[k];
      const std::uint32_t a = std::max(fi.first_frame, frame_in);
      const std::uint32_t b = std::min(fi.first_frame + fi.frame_count, frame_out);
      if (a >= b) continue;
      const pack::FragmentView view = buffers.fit(reader.fragment_shape(seq.part_first[p] + k));
      if (auto ok = reader.decode_fragment(sequence, part, k, view); !ok) return std::unexpected(ok.error());
      for (std::uint32_t f = a; f < b; ++f) {
        const std::size_t local = f - fi.first_frame;
        const std::size_t dst = std::size_t{f - frame_in};
        for (std::size_t j = 0; j < part_joints.size(); ++j)
          m.rotations[dst * joints + part_joints[j]] = view.rotations[local * view.joint_count + j];
        for (std::size_t j = 0; j < part_translated.size(); ++j)
          m.translations[dst * joints + part_translated[j]] =
              view.translations[local * view.translated_count + j];
        for (std::size_t i = 0; i < view.marker_count && i < markers; ++i) {
          out.markers.positions[dst * markers + i] = view.markers[local * view.marker_count + i];
          out.markers.valid[dst * markers + i] = view.marker_valid[local * view.marker_count + i];
        }
      }
    }
  }
  return out;
}

}  // namespace signcom::tool
