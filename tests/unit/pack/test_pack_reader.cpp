// The pack reader on the committed golden version-1 pack (written by
// tests/unit/packer/make_golden_pack.cpp): its content reads back; a future version is refused with
// a message naming both versions; every single-byte flip and every truncation is reported, never a
// crash; errors name the section or fragment.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "golden_pack.h"
#include "pack_test_data.h"
#include "pack_tolerances.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/packer/fragment_encoder.h"  // rotation_precision_from_skeleton, for tolerances
#include "tolerances.h"

namespace {

namespace g = signcom::test::golden;
using signcom::BodyPart;
using signcom::ErrorCode;
using signcom::pack::FragmentView;
using signcom::pack::PackReader;

const char* kGoldenPath = SIGNCOM_TEST_DATA "/pack/golden-v1.scpk";

std::vector<std::byte> golden_bytes() {
  std::ifstream f(kGoldenPath, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(c.size());
  std::transform(c.begin(), c.end(), b.begin(), [](char x) { return static_cast<std::byte>(x); });
  return b;
}

// Rotation angle from a to b, computed in double from the relative rotation (a dot product near 1
// in float cannot resolve angles under about 7e-4 rad).
float angle_between(const glm::quat& a, const glm::quat& b) {
  const glm::dquat r = glm::conjugate(glm::normalize(glm::dquat(a))) * glm::normalize(glm::dquat(b));
  return static_cast<float>(2.0 * std::atan2(glm::length(glm::dvec3(r.x, r.y, r.z)), std::abs(r.w)));
}

// Decodes fragment `index` into freshly sized buffers.
struct Decoded {
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations, markers;
  std::vector<std::uint8_t> valid;
  FragmentView view;
};
Decoded decode(const PackReader& r, std::uint32_t index) {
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
  auto ok = r.decode_fragment(index, d.view);
  EXPECT_TRUE(ok) << ok.error().to_string();
  return d;
}

// The committed golden pack of `version` reads back to its definition (golden_pack.h). Markers:
// version 1's payloads (codec version 2) quantise them over each fragment's range; version 2's
// (codec version 3) on the absolute grid of marker_step.
void check_golden(const std::string& path, std::uint32_t version, float marker_tolerance) {
  auto pack = PackReader::open(path);
  ASSERT_TRUE(pack) << pack.error().to_string();
  const PackReader& r = *pack;
  EXPECT_EQ(r.format_version(), version);
  EXPECT_EQ(r.blocks().size(), version == 1 ? 0u : 3u);
  EXPECT_EQ(r.page_size(), 4096u);
  EXPECT_EQ(r.sections().size(), 6u);
  EXPECT_EQ(r.unit(), g::kUnit);
  const signcom::Skeleton want = signcom::test::small_skeleton();
  EXPECT_EQ(r.skeleton().names, want.names);
  EXPECT_EQ(r.skeleton().parents, want.parents);
  EXPECT_EQ(r.skeleton().parts, want.parts);
  EXPECT_EQ(r.skeleton().offsets, want.offsets);
  ASSERT_EQ(r.skeleton().end_sites.size(), 1u);
  EXPECT_EQ(r.skeleton().end_sites[0].parent, want.end_sites[0].parent);
  EXPECT_EQ(r.skeleton().end_sites[0].offset, want.end_sites[0].offset);
  EXPECT_EQ(std::vector<std::uint8_t>(r.animated_translation().begin(), r.animated_translation().end()),
            (std::vector<std::uint8_t>{1, 0, 0, 0, 0}));
  const auto index = g::index_blob();
  const auto face = g::face_blob();
  EXPECT_TRUE(std::ranges::equal(r.index_section(), index));
  EXPECT_TRUE(std::ranges::equal(r.face_section(), face));
  EXPECT_EQ(r.fragment_frames(), g::kFragmentFrames);
  ASSERT_EQ(r.sequences().size(), 2u);
  EXPECT_EQ(r.sequences()[0].name, g::kSeq0Name);
  EXPECT_EQ(r.sequences()[0].frame_count, g::kSeq0Frames);
  EXPECT_NEAR(r.sequences()[0].rate, 1.0 / g::kSeq0FrameTime, 1e-9);
  EXPECT_TRUE(std::ranges::equal(r.sequences()[0].marker_labels, std::vector<std::string>{"M0", "M1", "M2"}));
  EXPECT_EQ(r.sequences()[1].name, g::kSeq1Name);
  EXPECT_EQ(r.sequences()[1].frame_count, g::kSeq1Frames);
  EXPECT_NEAR(r.sequences()[1].rate, 1.0 / g::kSeq1FrameTime, 1e-9);
  EXPECT_TRUE(r.sequences()[1].marker_labels.empty());
  EXPECT_EQ(r.fragments().size(), 2u * 5 + 1u * 4);

  const auto precision = signcom::packer::rotation_precision_from_skeleton(want);
  for (std::uint32_t i = 0; i < r.fragments().size(); ++i) {
    const auto& f = r.fragments()[i];
    const Decoded d = decode(r, i);
    const auto joints = r.part_joints(f.part);
    for (std::uint32_t t = 0; t < f.frame_count; ++t) {
      const std::uint32_t frame = f.first_frame + t;
      for (std::size_t j = 0; j < joints.size(); ++j)
        EXPECT_LE(angle_between(d.rotations[t * joints.size() + j],
                                signcom::test::synthetic_rotation(joints[j], frame)),
                  signcom::test::pack_rotation_angle(g::kRotationBits, precision[joints[j]]));
      for (std::size_t k = 0; k < d.view.translated_count; ++k)
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(d.translations[t][c], signcom::test::synthetic_root(frame)[c],
                      signcom::test::codec_position(20.0f, g::kPositionBits, 200.0f));
      for (std::size_t m = 0; m < d.view.marker_count; ++m) {
        const bool valid = signcom::test::synthetic_marker_valid(m, frame);
        EXPECT_EQ(d.valid[t * g::kSeq0Markers + m], valid ? 1 : 0);
        if (!valid) continue;
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(d.markers[t * g::kSeq0Markers + m][c], signcom::test::synthetic_marker(m, frame)[c],
                      marker_tolerance);
      }
    }
  }
  EXPECT_TRUE(r.verify().empty());
}

TEST(PackReader, GoldenV1LoadsAndMatchesItsDefinition) {
  check_golden(kGoldenPath, 1, signcom::test::codec_position(10.0f, g::kPositionBits, 10.0f));
}

TEST(PackReader, GoldenV2LoadsAndMatchesItsDefinition) {
  check_golden(SIGNCOM_TEST_DATA "/pack/golden-v2.scpk", 2, g::kMarkerStep * 0.5f + 1e-5f);
}

TEST(PackReader, FutureVersionIsRefusedNamingBothVersions) {
  auto bytes = golden_bytes();
  ASSERT_GT(bytes.size(), 8u);
  bytes[4] = std::byte{3};  // u32 format version at byte 4
  auto r = PackReader::from_bytes(bytes);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::bad_version);
  EXPECT_NE(r.error().message.find("version 3"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("supports versions 1, 2"), std::string::npos) << r.error().message;
}

// Flips bytes (all 8 bits) in turn: open() refuses the pack or verify() reports it. Padding is
// checked to be zero, so no byte is exempt. Every byte before the fragments section and every
// payload byte is flipped; of the zero padding after each payload, the first and last 16 bytes and
// every 97th byte (a full verify() per padding byte would take half a minute in a Debug build; set
// SIGNCOM_EXHAUSTIVE=1 to flip them all).
TEST(PackReader, EveryByteFlipIsDetected) {
  const auto original = golden_bytes();
  ASSERT_FALSE(original.empty());
  auto good = PackReader::from_bytes(original);
  ASSERT_TRUE(good);
  const bool exhaustive = std::getenv("SIGNCOM_EXHAUSTIVE") != nullptr;
  std::vector<std::uint8_t> in_padding(original.size(), 0);
  std::vector<std::size_t> run_start(original.size(), 0), run_end(original.size(), 0);
  for (const auto& f : good->fragments()) {
    const std::size_t b = f.offset + f.size, e = signcom::pack::format::align_up(b, 4096);
    for (std::size_t i = b; i < e; ++i) {
      in_padding[i] = 1;
      run_start[i] = b;
      run_end[i] = e;
    }
  }
  std::vector<std::byte> bytes = original;
  std::size_t refused_at_open = 0, flipped = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (!exhaustive && in_padding[i] != 0 && i - run_start[i] >= 16 && run_end[i] - i > 16 && i % 97 != 0)
      continue;
    ++flipped;
    bytes[i] ^= std::byte{0xFF};
    auto r = PackReader::from_bytes(bytes);
    if (r) {
      EXPECT_FALSE(r->verify().empty()) << "flip at byte " << i << " went unnoticed";
    } else {
      ++refused_at_open;
    }
    bytes[i] = original[i];
  }
  // Everything before the fragments section is checked at open.
  EXPECT_GE(refused_at_open, good->sections()[5].offset);
  EXPECT_GT(flipped, refused_at_open);
}

TEST(PackReader, TruncationAtEveryPageBoundaryIsRefused) {
  const auto bytes = golden_bytes();
  ASSERT_EQ(bytes.size() % 4096, 0u);
  for (std::size_t size = 0; size < bytes.size(); size += 4096) {
    auto r = PackReader::from_bytes(std::span(bytes).first(size));
    ASSERT_FALSE(r) << size;
    EXPECT_EQ(r.error().code, ErrorCode::truncated) << size << ": " << r.error().to_string();
  }
  for (std::size_t size : {1u, 47u, 48u, 100u, 239u, 240u, 241u}) {
    auto r = PackReader::from_bytes(std::span(bytes).first(size));
    ASSERT_FALSE(r) << size;
    EXPECT_EQ(r.error().code, ErrorCode::truncated) << size << ": " << r.error().to_string();
  }
  std::vector<std::byte> longer = bytes;
  longer.push_back(std::byte{0});
  auto r = PackReader::from_bytes(longer);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::bad_value);
}

TEST(PackReader, NotAPackIsRefusedWithDistinctCodes) {
  auto r = PackReader::from_bytes({});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::truncated);
  std::vector<std::byte> junk(8192, std::byte{0x41});
  r = PackReader::from_bytes(junk);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::bad_magic);
  auto missing = PackReader::open(SIGNCOM_TEST_DATA "/pack/does-not-exist.scpk");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::io);
  // Random bytes behind a valid magic and version never crash the reader.
  std::mt19937 rng(1234);
  for (int round = 0; round < 2000; ++round) {
    std::vector<std::byte> b(rng() % 9000);
    for (auto& x : b) x = static_cast<std::byte>(rng());
    if (b.size() >= 8) {
      std::memcpy(b.data(), "SCPK\x01\x00\x00\x00", 8);
    }
    auto p = PackReader::from_bytes(b);
    if (p) (void)p->verify();
  }
}

TEST(PackReader, ErrorsNameTheSectionOrFragment) {
  auto bytes = golden_bytes();
  auto good = PackReader::from_bytes(bytes);
  ASSERT_TRUE(good);
  const auto index = good->sections()[2];
  ASSERT_EQ(index.id, signcom::pack::format::SectionId::index);
  std::vector<std::byte> damaged = bytes;
  damaged[index.offset] ^= std::byte{1};
  auto r = PackReader::from_bytes(damaged);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::checksum);
  EXPECT_EQ(r.error().where, "pack section 'index'");

  // A damaged payload: the table still opens, the fragment is refused by name.
  const auto& f =
      good->fragments()[good->sequences()[1].part_first[static_cast<int>(BodyPart::RightFingers)]];
  damaged = bytes;
  damaged[f.offset + 1] ^= std::byte{1};
  auto p = PackReader::from_bytes(damaged);
  ASSERT_TRUE(p) << p.error().to_string();
  auto payload = p->fragment_payload(1, BodyPart::RightFingers, 0);
  ASSERT_FALSE(payload);
  EXPECT_EQ(payload.error().code, ErrorCode::checksum);
  EXPECT_EQ(payload.error().where,
            "fragment seq 1 'take02' part RightFingers #0 @byte " + std::to_string(f.offset));
  const auto issues = p->verify();
  ASSERT_EQ(issues.size(), 2u);  // the fragments section checksum and the fragment's
  EXPECT_EQ(issues[0].where, "pack section 'fragments'");
  EXPECT_EQ(issues[1].where, payload.error().where);
}

}  // namespace
