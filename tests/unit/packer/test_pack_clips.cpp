// Whole packs of real clips, written by the packer with its defaults and read back by the player's
// reader: pirouette.bvh (CMU, 43 joints, 120 fps), the sample corpus's take01 (62 joints, 100 Hz)
// and the real lexicon's four DSGS signs, pose-imported (assets/lexicon/sgg's MediaPipe keypoints
// solved onto take01's skeleton at 100 Hz by the pose solver, as the lexicon pack holds them: one
// sequence each, 971 frames in all). The file, padding and metadata included, against raw28
// (frames x joints x 28 bytes: a float32 quaternion and translation per joint, the baseline ACL and
// ozz-animation figures use), and the largest model-space error of any joint or end site over every
// frame. Floors: padding <= 10 % of the file, raw28 : file >= 20 : 1 at <= 0.30 mm. The figures are
// printed (docs/pack-format.md, "Figures").

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "cmu_parts.h"
#include "signcom/core/skeleton.h"
#include "signcom/import/bvh.h"
#include "signcom/import/pose.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/packer/pack_writer.h"
#include "signcom/posesolve/solver.h"
#include "signcom/synth/skeleton.h"

namespace {

using signcom::BodyPart;
using signcom::Motion;
using signcom::pack::FragmentBuffers;
using signcom::pack::PackReader;

Motion read_clip(const std::string& path) {
  auto file = signcom::import::read_bvh_file(path);
  EXPECT_TRUE(file) << file.error().to_string();
  return file ? std::move(file->motion) : Motion{};
}

struct Figures {
  std::uint64_t payload = 0, padding = 0, metadata = 0, file = 0, raw28 = 0;
  // Version 2: the padding the same extents would need if each started on a page, and if each were
  // fitted to its fewest pages whatever the zeros.
  std::uint64_t padding_page_aligned = 0, padding_fitted = 0;
  double max_error_mm = 0.0;
};

// Zeros before the extents of `r` if each were placed by `place` (end, size) -> offset.
template <class Place>
std::uint64_t padding_if(const PackReader& r, Place place) {
  std::uint64_t end = r.sections()[5].offset, zeros = 0;
  for (const auto& b : r.blocks()) {
    const std::uint64_t at = place(end, b.size);
    zeros += at - end;
    end = at + b.size;
  }
  return zeros;
}

// Packs `clips` alone, one sequence each (format `version`, default options), reads the pack back,
// and measures. The clips share one skeleton.
Figures pack_clip(const std::vector<Motion>& clips, std::uint32_t version) {
  signcom::packer::PackInput in;
  in.skeleton = clips.front().skeleton;
  for (std::size_t c = 0; c < clips.size(); ++c)
    in.sequences.push_back({"clip" + std::to_string(c), &clips[c], nullptr});
  in.format_version = version;
  signcom::packer::PackStats st;
  auto bytes = signcom::packer::build_pack_bytes(in, &st);
  EXPECT_TRUE(bytes) << bytes.error().to_string();
  if (!bytes) return {};
  auto r = PackReader::from_bytes(*bytes);
  EXPECT_TRUE(r) << r.error().to_string();
  if (!r) return {};
  EXPECT_TRUE(r->verify().empty());
  Figures fig;
  fig.payload = st.packed_bytes;
  fig.padding = st.padding_bytes;
  fig.metadata = st.metadata_bytes;
  fig.file = bytes->size();
  for (const Motion& m : clips) fig.raw28 += std::uint64_t{m.frame_count} * m.joint_count() * 28;
  namespace fmt = signcom::pack::format;
  const std::uint64_t inner = fig.padding - padding_if(*r, [](std::uint64_t e, std::uint64_t n) {
                                return fmt::place_extent(e, n, 4096);
                              });  // the 16-byte alignment inside extents
  fig.padding_page_aligned =
      inner + padding_if(*r, [](std::uint64_t e, std::uint64_t) { return fmt::align_up(e, 4096); });
  fig.padding_fitted =
      inner + padding_if(*r, [](std::uint64_t e, std::uint64_t n) {
        const std::uint64_t packed = fmt::align_up(e, 16);
        return fmt::pages_touched(packed, n, 4096) == (n + 4095) / 4096 ? packed : fmt::align_up(e, 4096);
      });

  // Decode every fragment through the reader into a copy of its clip.
  std::vector<Motion> decoded = clips;
  const std::size_t jc = in.skeleton.joint_count();
  for (std::uint32_t i = 0; i < r->fragments().size(); ++i) {
    const auto& f = r->fragments()[i];
    EXPECT_LT(f.sequence, decoded.size());
    if (f.sequence >= decoded.size()) return {};
    Motion& d = decoded[f.sequence];
    FragmentBuffers buffers;
    const auto v = buffers.fit(r->fragment_shape(i));
    auto ok = r->decode_fragment(i, v);
    EXPECT_TRUE(ok) << ok.error().to_string();
    const auto joints = r->part_joints(f.part);
    const auto translated = r->part_translated_joints(f.part);
    for (std::uint32_t t = 0; t < f.frame_count; ++t) {
      const std::size_t frame = f.first_frame + t;
      for (std::size_t k = 0; k < joints.size(); ++k)
        d.rotations[frame * jc + joints[k]] = v.rotations[t * joints.size() + k];
      for (std::size_t k = 0; k < translated.size(); ++k)
        d.translations[frame * jc + translated[k]] = v.translations[t * translated.size() + k];
    }
  }
  const std::size_t points = jc + in.skeleton.end_sites.size();
  std::vector<glm::vec3> a(points), b(points);
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const Motion &m = clips[c], &d = decoded[c];
    for (std::uint32_t f = 0; f < m.frame_count; ++f) {
      signcom::model_space_positions(m.skeleton, m.frame_rotations(f), m.frame_translations(f), a);
      signcom::model_space_positions(m.skeleton, d.frame_rotations(f), d.frame_translations(f), b);
      for (std::size_t k = 0; k < points; ++k)  // every clip is in centimetres
        fig.max_error_mm = std::max(fig.max_error_mm, 10.0 * static_cast<double>(glm::length(a[k] - b[k])));
    }
  }
  return fig;
}

void report_and_check(const char* name, const std::vector<Motion>& clips) {
  const Figures v2 = pack_clip(clips, 2), v1 = pack_clip(clips, 1);
  std::uint32_t frames = 0;
  for (const Motion& m : clips) frames += m.frame_count;
  const auto pct = [](std::uint64_t a, std::uint64_t b) {
    return 100.0 * static_cast<double>(a) / static_cast<double>(b);
  };
  const auto ratio = [](std::uint64_t a, std::uint64_t b) {
    return static_cast<double>(a) / static_cast<double>(b);
  };
  for (const auto& [label, f] : {std::pair{"v2", v2}, std::pair{"v1", v1}})
    std::printf(
        "%s %s: %u frames x %zu joints, raw28 %llu B; payload %llu B (%.1f:1), padding %llu B (%.1f%% of the "
        "file), metadata %llu B, file %llu B (%.1f:1); max error %.3f mm\n",
        name, label, frames, clips.front().joint_count(), static_cast<unsigned long long>(f.raw28),
        static_cast<unsigned long long>(f.payload), ratio(f.raw28, f.payload),
        static_cast<unsigned long long>(f.padding), pct(f.padding, f.file),
        static_cast<unsigned long long>(f.metadata), static_cast<unsigned long long>(f.file),
        ratio(f.raw28, f.file), f.max_error_mm);
  std::printf(
      "%s v2 with page-aligned extents: padding %.1f%% of the file; with extents fitted to their fewest "
      "pages: "
      "%.1f%%\n",
      name, pct(v2.padding_page_aligned, v2.file - v2.padding + v2.padding_page_aligned),
      pct(v2.padding_fitted, v2.file - v2.padding + v2.padding_fitted));
  // The same payloads in both versions; version 2 only removes padding.
  EXPECT_EQ(v2.payload, v1.payload);
  EXPECT_DOUBLE_EQ(v2.max_error_mm, v1.max_error_mm);
  EXPECT_LT(v2.file, v1.file);
  EXPECT_LE(pct(v2.padding, v2.file), 10.0) << name;
  EXPECT_GE(ratio(v2.raw28, v2.file), 20.0) << name;
  EXPECT_LE(v2.max_error_mm, 0.30) << name;
}

TEST(PackClips, Pirouette) {
  Motion m = read_clip(SIGNCOM_TEST_DATA "/bvh/pirouette.bvh");
  ASSERT_GT(m.frame_count, 0u);
  for (std::size_t j = 0; j < m.joint_count(); ++j)
    m.skeleton.parts[j] = signcom::test::cmu_part(m.skeleton.names[j]);
  report_and_check("pirouette.bvh", {m});
}

TEST(PackClips, SampleTake01) {
  Motion m = read_clip(SIGNCOM_SOURCE_DIR "/assets/corpus/take01.bvh");
  ASSERT_GT(m.frame_count, 0u);
  const signcom::Skeleton signer = signcom::synth::make_signer_skeleton();
  for (std::size_t j = 0; j < m.joint_count(); ++j) {
    const int k = signer.find(m.skeleton.names[j]);
    ASSERT_GE(k, 0) << m.skeleton.names[j];
    m.skeleton.parts[j] = signer.parts[static_cast<std::size_t>(k)];
  }
  report_and_check("take01.bvh", {m});
}

// The real lexicon's four DSGS signs (assets/lexicon/sgg, index order: MediaPipe Holistic keypoints
// of real signers), each solved by the pose solver onto take01's skeleton at 100 Hz in centimetres,
// the motion `signcom-dbtool pack assets/lexicon/lexicon.toml` packs for them (its face markers
// aside); the signer skeleton's parts, as for take01.
TEST(PackClips, LexiconSignsPoseImported) {
  auto bvh = signcom::import::read_bvh_file(SIGNCOM_SOURCE_DIR "/assets/corpus/take01.bvh");
  ASSERT_TRUE(bvh) << bvh.error().to_string();
  signcom::Skeleton skeleton = bvh->motion.skeleton;
  const signcom::Skeleton signer = signcom::synth::make_signer_skeleton();
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
    const int k = signer.find(skeleton.names[j]);
    ASSERT_GE(k, 0) << skeleton.names[j];
    skeleton.parts[j] = signer.parts[static_cast<std::size_t>(k)];
  }
  std::vector<Motion> signs;
  for (const char* name : {"essen", "kinder", "kleine", "pizza"}) {
    const std::string path = std::string(SIGNCOM_SOURCE_DIR "/assets/lexicon/sgg/") + name + ".pose";
    auto pose = signcom::import::read_pose_file(path);
    ASSERT_TRUE(pose) << pose.error().to_string();
    auto solved = signcom::posesolve::solve_pose(*pose, skeleton, {}, path);
    ASSERT_TRUE(solved) << solved.error().to_string();
    signs.push_back(std::move(solved->motion));
  }
  ASSERT_EQ(signs[0].frame_count + signs[1].frame_count + signs[2].frame_count + signs[3].frame_count, 971u);
  report_and_check("lexicon sgg x 4 (pose-imported)", signs);
}

}  // namespace
