#pragma once
// Packs for the streamer tests, built in memory or on disk with the real writer (signcom::packer),
// and direct decodes of their fragments to compare sampling against.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "pack_test_data.h"
#include "signcom/core/motion.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/packer/pack_writer.h"

namespace signcom::test {

// A motion that turns every joint by 0.2 rad per frame, so that interpolation between frames is
// measurable in float (the pack tests' motion moves 0.017 rad per frame).
inline Motion fast_motion(const Skeleton& skeleton, std::uint32_t frames) {
  Motion m = synthetic_motion(skeleton, frames);
  const std::size_t n = skeleton.joint_count();
  for (std::uint32_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < n; ++j) {
      const glm::vec3 axis = glm::normalize(glm::vec3(1.0f, 0.3f * static_cast<float>(j), 0.5f));
      m.rotations[f * n + j] =
          glm::angleAxis(0.2f * static_cast<float>(f) + 0.1f * static_cast<float>(j), axis);
    }
  return m;
}

// Two sequences over small_skeleton(): "fast" (21 frames: fragments of 8 + 8 + 5, 4 face markers)
// and "slow" (40 frames of the pack tests' motion, no face).
struct StreamFixture {
  static constexpr std::uint32_t kFastFrames = 21;
  static constexpr std::uint32_t kSlowFrames = 40;
  static constexpr std::uint32_t kFragmentFrames = 8;
  static constexpr std::size_t kMarkers = 4;
  Skeleton skeleton = small_skeleton();
  Motion fast = fast_motion(skeleton, kFastFrames);
  Motion slow = synthetic_motion(skeleton, kSlowFrames);
  MarkerSet face = synthetic_markers(kMarkers, kFastFrames);

  packer::PackInput input() const {
    packer::PackInput in;
    in.skeleton = skeleton;
    in.sequences = {{"fast", &fast, &face}, {"slow", &slow, nullptr}};
    in.fragment_frames = kFragmentFrames;
    return in;
  }
};

// One fragment decoded with the reader, bypassing the streamer.
struct Decoded {
  pack::FragmentView view;
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations, markers;
  std::vector<std::uint8_t> valid;
};

inline Decoded decode_direct(const pack::PackReader& r, std::uint32_t index) {
  Decoded d;
  d.view = r.fragment_shape(index);
  d.rotations.resize(std::size_t{d.view.frame_count} * d.view.joint_count);
  d.translations.resize(std::size_t{d.view.frame_count} * d.view.translated_count);
  d.markers.resize(std::size_t{d.view.frame_count} * d.view.marker_count);
  d.valid.resize(d.markers.size());
  d.view.rotations = d.rotations;
  d.view.translations = d.translations;
  d.view.markers = d.markers;
  d.view.marker_valid = d.valid;
  if (!r.decode_fragment(index, d.view)) d.view.frame_count = 0;
  return d;
}

// The full local pose of sequence `seq` at integer frame `frame`, decoded directly: rotations and
// translations of every joint (translations of joints without animated translation are left 0).
struct DirectPose {
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
};

inline DirectPose direct_pose(const pack::PackReader& r, std::uint32_t seq, std::uint32_t frame) {
  DirectPose p;
  const std::size_t n = r.skeleton().joint_count();
  p.rotations.assign(n, glm::quat(1, 0, 0, 0));
  p.translations.assign(n, glm::vec3(0.0f));
  for (int part = 0; part < static_cast<int>(BodyPart::Face); ++part) {
    const auto bp = static_cast<BodyPart>(part);
    const auto i = r.fragment_index(seq, bp, frame);
    if (!i) continue;
    const Decoded d = decode_direct(r, *i);
    const std::uint32_t local = frame - r.fragments()[*i].first_frame;
    const auto joints = r.part_joints(bp);
    for (std::size_t k = 0; k < joints.size(); ++k)
      p.rotations[joints[k]] = d.rotations[local * joints.size() + k];
    const auto moved = r.part_translated_joints(bp);
    for (std::size_t k = 0; k < moved.size(); ++k)
      p.translations[moved[k]] = d.translations[local * moved.size() + k];
  }
  return p;
}

// A fresh scratch folder under the temporary directory.
inline std::filesystem::path stream_scratch(const std::string& name) {
  const auto d =
      std::filesystem::temp_directory_path() / ("signcom_stream_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace signcom::test
