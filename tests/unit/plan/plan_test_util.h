#pragma once
// Shared by the planner tests: the sample pack (built once with the real signcom-dbtool), decoded
// takes, and the angular acceleration and jerk of a pose sequence.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "signcom/pack/pack_reader.h"

#ifndef SIGNCOM_SAMPLE_PACK_NAME
#define SIGNCOM_SAMPLE_PACK_NAME "plan_sample.scpk"
#endif

namespace signcom::test {

// Packs assets/corpus into the build tree once per process (one file name per test binary, so that
// binaries running side by side do not write the same file); empty path when the corpus is missing.
inline std::filesystem::path sample_pack_path() {
  static const std::filesystem::path path = [] {
    const std::filesystem::path src(SIGNCOM_SOURCE_DIR);
    const std::filesystem::path out = std::filesystem::path(SIGNCOM_BINARY_DIR) / SIGNCOM_SAMPLE_PACK_NAME;
    if (!std::filesystem::exists(src / "assets/corpus/corpus.toml")) return std::filesystem::path();
    const std::string cmd = std::string("\"") + SIGNCOM_DBTOOL + "\" pack \"" +
                            (src / "assets/corpus/corpus.toml").string() + "\" -o \"" + out.string() +
                            "\" > /dev/null";
    if (std::system(cmd.c_str()) != 0) return std::filesystem::path();
    return out;
  }();
  return path;
}

// Local rotations of every joint of sequence `seq`, frame-major, decoded from the pack.
inline std::vector<glm::quat> decode_rotations(const pack::PackReader& pack, std::uint32_t seq) {
  const std::size_t nj = pack.skeleton().joint_count();
  const auto& info = pack.sequences()[seq];
  std::vector<glm::quat> out(std::size_t{info.frame_count} * nj, glm::quat(1, 0, 0, 0));
  const auto max = pack.max_fragment_shape();
  std::vector<glm::quat> rot(max.rotations);
  std::vector<glm::vec3> trans(max.translations);
  for (int pi = 0; pi < kBodyPartCount; ++pi) {
    const auto part = static_cast<BodyPart>(pi);
    if (part == BodyPart::Face) continue;
    const auto joints = pack.part_joints(part);
    const auto frags = pack.fragments(seq, part);
    for (std::uint32_t k = 0; k < frags.size(); ++k) {
      pack::FragmentView v = pack.fragment_shape(info.part_first[static_cast<std::size_t>(pi)] + k);
      v.rotations = std::span(rot).first(std::size_t{v.frame_count} * v.joint_count);
      v.translations = std::span(trans).first(std::size_t{v.frame_count} * v.translated_count);
      EXPECT_TRUE(pack.decode_fragment(seq, part, k, v).has_value());
      for (std::uint32_t f = 0; f < v.frame_count && frags[k].first_frame + f < info.frame_count; ++f)
        for (std::size_t j = 0; j < joints.size(); ++j)
          out[(frags[k].first_frame + f) * nj + joints[j]] = rot[f * v.joint_count + j];
    }
  }
  return out;
}

// Per frame, the largest angular acceleration and jerk over the joints (rad/s^2, rad/s^3) of a
// sequence of local poses at `rate`: angular velocity from consecutive rotations (axis x angle of
// q(f)^-1 q(f+1), times the rate), then finite differences. Entries 0..2 and the last are 0.
struct AngularPeaks {
  std::vector<double> accel, jerk;
};
inline AngularPeaks angular_peaks(const std::vector<glm::quat>& rot, std::size_t joints, double rate) {
  const std::size_t frames = rot.size() / joints;
  AngularPeaks p;
  p.accel.assign(frames, 0.0);
  p.jerk.assign(frames, 0.0);
  if (frames < 4) return p;
  std::vector<glm::dvec3> w((frames - 1) * joints);
  for (std::size_t f = 0; f + 1 < frames; ++f)
    for (std::size_t j = 0; j < joints; ++j) {
      glm::dquat d = glm::inverse(glm::dquat(rot[f * joints + j])) * glm::dquat(rot[(f + 1) * joints + j]);
      if (d.w < 0.0) d = -d;
      const double s = std::sqrt(std::max(0.0, 1.0 - d.w * d.w));
      const double angle = 2.0 * std::atan2(s, d.w);
      const glm::dvec3 axis = s > 1e-12 ? glm::dvec3(d.x, d.y, d.z) / s : glm::dvec3(0.0);
      w[f * joints + j] = axis * angle * rate;
    }
  for (std::size_t f = 2; f + 1 < frames; ++f)
    for (std::size_t j = 0; j < joints; ++j) {
      const glm::dvec3 a1 = (w[f * joints + j] - w[(f - 1) * joints + j]) * rate;
      const glm::dvec3 a0 = (w[(f - 1) * joints + j] - w[(f - 2) * joints + j]) * rate;
      p.accel[f] = std::max(p.accel[f], glm::length(a1));
      p.jerk[f] = std::max(p.jerk[f], glm::length(a1 - a0) * rate);
    }
  return p;
}

inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace signcom::test
