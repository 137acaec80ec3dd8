// Decoding a frame range of a fragment (PackReader::decode_payload_frames, decode_fragment_frames):
// every frame it returns is bit for bit the whole fragment's decode of that frame, on the range
// boundaries that matter (first and last frame, the 4-frame groups of the rotation rebuild, the
// 8-sample bytes of the validity mask), on real motion (pirouette.bvh with face markers, both
// symbol codings), the golden packs (codec versions 2 and 3) and Draco's own decoder; ranges that
// are empty or leave the fragment are refused.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cmu_parts.h"
#include "pack_test_data.h"
#include "signcom/import/bvh.h"
#include "signcom/pack/fragment_codec.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/packer/fragment_encoder.h"
#include "signcom/packer/pack_writer.h"

namespace {

using signcom::ErrorCode;
using signcom::pack::FragmentBuffers;
using signcom::pack::FragmentView;
using signcom::pack::FrameRange;
using signcom::pack::PackReader;

// The ranges checked in a fragment of `frames` frames: all of them up to 16 frames, else every
// first and end among the fragment's ends, its middle and the offsets 1 to 5 from each.
std::vector<FrameRange> ranges_of(std::uint32_t frames) {
  std::set<std::uint32_t> marks;
  if (frames <= 16) {
    for (std::uint32_t f = 0; f <= frames; ++f) marks.insert(f);
  } else {
    for (std::uint32_t anchor : {0u, frames / 2, frames})
      for (int d = -5; d <= 5; ++d) {
        const auto m = static_cast<std::int64_t>(anchor) + d;
        if (m >= 0 && m <= frames) marks.insert(static_cast<std::uint32_t>(m));
      }
  }
  std::vector<FrameRange> out;
  for (std::uint32_t first : marks)
    for (std::uint32_t end : marks)
      if (first < end && first < frames) out.push_back({first, end - first});
  return out;
}

template <class T>
bool rows_equal(std::span<const T> whole, std::span<const T> part, std::size_t width, FrameRange range) {
  // memcmp's pointers must not be null, even for no bytes (an empty channel's spans are).
  if (width == 0 || range.count == 0) return true;
  return std::memcmp(whole.data() + std::size_t{range.first} * width, part.data(),
                     std::size_t{range.count} * width * sizeof(T)) == 0;
}

// decode(range, view) decodes a range into view; whole is the fragment's full decode.
template <class Decode>
void expect_ranges_match(const FragmentView& whole, Decode&& decode, const std::string& what) {
  FragmentBuffers buffers;
  for (const FrameRange range : ranges_of(whole.frame_count)) {
    FragmentView shape = whole;
    shape.frame_count = range.count;
    FragmentView part = buffers.fit(shape);
    part.frame_count = whole.frame_count;
    const auto ok = decode(range, part);
    ASSERT_TRUE(ok) << what << " [" << range.first << ", +" << range.count << "): " << ok.error().to_string();
    const auto at = [&] {
      return what + " [" + std::to_string(range.first) + ", +" + std::to_string(range.count) + ")";
    };
    EXPECT_TRUE(rows_equal<glm::quat>(whole.rotations, part.rotations, whole.joint_count, range)) << at();
    EXPECT_TRUE(rows_equal<glm::vec3>(whole.translations, part.translations, whole.translated_count, range))
        << at();
    EXPECT_TRUE(rows_equal<glm::vec3>(whole.markers, part.markers, whole.marker_count, range)) << at();
    EXPECT_TRUE(rows_equal<std::uint8_t>(whole.marker_valid, part.marker_valid, whole.marker_count, range))
        << at();
  }
}

// Every fragment of `r`, every range of ranges_of, against decode_payload of the whole fragment.
void expect_pack_ranges_match(const PackReader& r, const std::string& name) {
  FragmentBuffers whole_buffers;
  for (std::uint32_t i = 0; i < r.fragments().size(); ++i) {
    const auto payload = r.fragment_payload(i);
    ASSERT_TRUE(payload) << payload.error().to_string();
    const FragmentView whole = whole_buffers.fit(r.fragment_shape(i));
    const auto ok = r.decode_payload(i, *payload, whole);
    ASSERT_TRUE(ok) << ok.error().to_string();
    expect_ranges_match(
        whole,
        [&](FrameRange range, const FragmentView& v) {
          return r.decode_payload_frames(i, *payload, v, range);
        },
        name + " " + r.fragment_where(i));
  }
}

signcom::Motion pirouette() {
  auto file = signcom::import::read_bvh_file(SIGNCOM_TEST_DATA "/bvh/pirouette.bvh");
  EXPECT_TRUE(file) << file.error().to_string();
  if (!file) return {};
  signcom::Motion m = std::move(file->motion);
  for (std::size_t j = 0; j < m.joint_count(); ++j)
    m.skeleton.parts[j] = signcom::test::cmu_part(m.skeleton.names[j]);
  return m;
}

// pirouette.bvh (592 frames: four whole 128-frame blocks and a partial one) with 43 synthetic
// face markers, some invalid, in both symbol codings.
TEST(PackFrames, RangesMatchTheWholeDecodeOnPirouette) {
  const signcom::Motion m = pirouette();
  ASSERT_GT(m.frame_count, 0u);
  const signcom::MarkerSet face = signcom::test::synthetic_markers(43, m.frame_count, 1.0 / m.frame_time);
  for (bool smallest : {false, true}) {
    signcom::packer::PackInput in;
    in.skeleton = m.skeleton;
    in.sequences.push_back({"pirouette", &m, &face});
    in.codec.smallest_symbols = smallest;
    const auto bytes = signcom::packer::build_pack_bytes(in);
    ASSERT_TRUE(bytes) << bytes.error().to_string();
    const auto r = PackReader::from_bytes(*bytes);
    ASSERT_TRUE(r) << r.error().to_string();
    expect_pack_ranges_match(*r, smallest ? "smallest symbols" : "tagged");
  }
}

// The committed packs: 8-frame fragments, a partial last one, codec version 2 (golden-v1) and 3.
TEST(PackFrames, RangesMatchTheWholeDecodeOnTheGoldenPacks) {
  for (const char* name : {"golden-v1.scpk", "golden-v2.scpk"}) {
    const auto r = PackReader::open(std::string(SIGNCOM_TEST_DATA "/pack/") + name);
    ASSERT_TRUE(r) << r.error().to_string();
    expect_pack_ranges_match(*r, name);
  }
}

// Sections sent through Draco's own decoder (an attribute id the fast path does not take, as in
// test_codec's FastPathMatchesDracosDecoder) keep the same frames.
TEST(PackFrames, RangesMatchThroughDracosDecoder) {
  const signcom::Motion m = pirouette();
  ASSERT_GE(m.frame_count, 128u);
  const signcom::MarkerSet face = signcom::test::synthetic_markers(11, 128);
  const std::uint16_t joints = 6;
  std::vector<glm::quat> rot(std::size_t{128} * joints);
  std::vector<glm::vec3> root(128);
  for (std::uint32_t f = 0; f < 128; ++f) {
    for (std::uint16_t j = 0; j < joints; ++j) rot[std::size_t{f} * joints + j] = m.frame_rotations(f)[j];
    root[f] = m.frame_translations(f)[0];
  }
  const signcom::packer::FragmentSource src{128, joints, 1, 11, rot, root, face.positions, face.valid, {}};
  auto bytes = signcom::packer::encode_fragment(src, {}).value();
  const char* draco = "DRACO";
  int sections = 0;
  for (auto it = bytes.begin();
       (it = std::search(it, bytes.end(), reinterpret_cast<const std::byte*>(draco),
                         reinterpret_cast<const std::byte*>(draco) + 5)) != bytes.end();
       ++it, ++sections)
    *(it + 11 + 4 + 6) = std::byte{1};
  ASSERT_GE(sections, 2);
  FragmentBuffers whole_buffers;
  const FragmentView whole = whole_buffers.fit({128, joints, 1, 11, {}, {}, {}, {}});
  const auto ok = signcom::pack::decode_fragment(bytes, whole);
  ASSERT_TRUE(ok) << ok.error().to_string();
  expect_ranges_match(
      whole,
      [&](FrameRange range, const FragmentView& v) {
        return signcom::pack::decode_fragment_frames(bytes, v, range);
      },
      "Draco's decoder");
}

TEST(PackFrames, RangesOutsideTheFragmentAreRefused) {
  const auto r = PackReader::open(SIGNCOM_TEST_DATA "/pack/golden-v2.scpk");
  ASSERT_TRUE(r) << r.error().to_string();
  const std::uint32_t i = 0;
  const auto payload = r->fragment_payload(i).value();
  FragmentBuffers buffers;
  const FragmentView v = buffers.fit(r->fragment_shape(i));
  const std::uint32_t frames = v.frame_count;
  for (const FrameRange bad : {FrameRange{0, 0}, FrameRange{frames, 1}, FrameRange{frames - 1, 2},
                               FrameRange{1, frames}, FrameRange{2, 0xffffffffu}}) {
    const auto ok = r->decode_payload_frames(i, payload, v, bad);
    ASSERT_FALSE(ok) << bad.first << " +" << bad.count;
    EXPECT_EQ(ok.error().code, ErrorCode::mismatch);
  }
  // Spans for fewer frames than the range.
  FragmentView small = v;
  small.rotations = small.rotations.first(small.joint_count);
  small.translations = small.translations.first(small.translated_count);
  small.markers = small.markers.first(small.marker_count);
  small.marker_valid = small.marker_valid.first(small.marker_count);
  EXPECT_TRUE(r->decode_payload_frames(i, payload, small, {frames - 1, 1}));
  const auto ok = r->decode_payload_frames(i, payload, small, {frames - 2, 2});
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::mismatch);
}

}  // namespace
