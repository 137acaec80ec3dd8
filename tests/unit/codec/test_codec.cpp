// Fragment codec: round trips per part type, error bounds tied to the bits, header errors, and a
// random-mutation robustness test of the decoder.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "signcom/pack/fragment_codec.h"
#include "signcom/packer/fragment_encoder.h"
#include "tolerances.h"

namespace {

using signcom::ErrorCode;
using signcom::pack::decode_fragment;
using signcom::pack::FragmentView;
using signcom::packer::CodecOptions;
using signcom::packer::encode_fragment;
using signcom::packer::FragmentSource;

// Smooth synthetic motion at 100 Hz: each joint turns about its own axis with a few sines.
std::vector<glm::quat> smooth_rotations(std::uint32_t frames, std::uint16_t joints, float speed = 1.0f) {
  std::vector<glm::quat> out(std::size_t{frames} * joints);
  for (std::uint32_t f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f) / 100.0f * speed;
    for (std::uint16_t j = 0; j < joints; ++j) {
      const float a = static_cast<float>(j) * 0.7f;
      const float rx = 0.8f * std::sin(1.3f * t + a);
      const float ry = 1.5f * std::sin(0.7f * t + 2.0f * a) + 0.3f * t;
      const float rz = 0.5f * std::cos(2.1f * t - a);
      glm::quat q = glm::angleAxis(ry, glm::vec3(0, 1, 0)) * glm::angleAxis(rx, glm::vec3(1, 0, 0)) *
                    glm::angleAxis(rz, glm::vec3(0, 0, 1));
      // Random hemisphere in the source: the codec must not care.
      if ((f * 7 + j) % 3 == 0) q = -q;
      out[std::size_t{f} * joints + j] = q;
    }
  }
  return out;
}

std::vector<glm::vec3> smooth_positions(std::uint32_t frames, std::uint16_t channels, float extent) {
  std::vector<glm::vec3> out(std::size_t{frames} * channels);
  for (std::uint32_t f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f) / 100.0f;
    for (std::uint16_t c = 0; c < channels; ++c) {
      const float a = static_cast<float>(c);
      out[std::size_t{f} * channels + c] =
          glm::vec3(extent * std::sin(0.9f * t + a), 90.0f + 0.1f * extent * std::cos(1.7f * t + a),
                    extent * 0.3f * t + a);
    }
  }
  return out;
}

// Rotation angle between two rotations, computed in double (acos near 1 is too coarse in float).
float angle_between(const glm::quat& a, const glm::quat& b) {
  const glm::dquat d = glm::conjugate(glm::normalize(glm::dquat(a))) * glm::normalize(glm::dquat(b));
  return static_cast<float>(2.0 * std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::abs(d.w)));
}

struct Decoded {
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<glm::vec3> markers;
  std::vector<std::uint8_t> valid;
  FragmentView view;
};

Decoded make_output(const FragmentSource& s) {
  Decoded d;
  const std::size_t f = s.frame_count;
  d.rotations.resize(f * s.joint_count);
  d.translations.resize(f * s.translated_count);
  d.markers.resize(f * s.marker_count);
  d.valid.resize(f * s.marker_count);
  d.view = FragmentView{s.frame_count, s.joint_count,  s.translated_count, s.marker_count,
                        d.rotations,   d.translations, d.markers,          d.valid};
  return d;
}

TEST(FragmentCodec, RotationsRoundTripWithinBitTolerance) {
  for (int bits : {8, 12, 14, 16}) {
    const std::uint32_t frames = 64;
    const std::uint16_t joints = 9;
    const auto rot = smooth_rotations(frames, joints);
    FragmentSource src{frames, joints, 0, 0, rot, {}, {}, {}, {}};
    auto bytes = encode_fragment(src, CodecOptions{bits, 16});
    ASSERT_TRUE(bytes) << bytes.error().to_string();
    Decoded out = make_output(src);
    auto ok = decode_fragment(*bytes, out.view);
    ASSERT_TRUE(ok) << ok.error().to_string();
    float worst = 0.0f;
    for (std::size_t i = 0; i < rot.size(); ++i) {
      EXPECT_NEAR(glm::length(out.rotations[i]), 1.0f, 1e-5f);
      worst = std::max(worst, angle_between(rot[i], out.rotations[i]));
    }
    EXPECT_LE(worst, signcom::test::codec_rotation_angle(bits)) << "bits " << bits;
  }
}

TEST(FragmentCodec, ConstantAndSingleFrameFragments) {
  for (std::uint32_t frames : {1u, 2u, 3u, 100u}) {
    std::vector<glm::quat> rot(std::size_t{frames} * 3,
                               glm::angleAxis(0.4f, glm::normalize(glm::vec3(1, 2, 3))));
    std::vector<glm::vec3> tr(frames, glm::vec3(1.0f, 2.0f, 3.0f));
    FragmentSource src{frames, 3, 1, 0, rot, tr, {}, {}, {}};
    auto bytes = encode_fragment(src, CodecOptions{});
    ASSERT_TRUE(bytes) << bytes.error().to_string();
    Decoded out = make_output(src);
    auto ok = decode_fragment(*bytes, out.view);
    ASSERT_TRUE(ok) << ok.error().to_string();
    for (std::size_t i = 0; i < rot.size(); ++i) {
      EXPECT_LE(angle_between(rot[i], out.rotations[i]), signcom::test::codec_rotation_angle(14));
    }
    for (std::size_t i = 0; i < tr.size(); ++i) EXPECT_EQ(out.translations[i], tr[i]);
  }
}

TEST(FragmentCodec, TranslationsRoundTripWithinBitTolerance) {
  const std::uint32_t frames = 128;
  const auto tr = smooth_positions(frames, 2, 150.0f);
  const auto rot = smooth_rotations(frames, 2);
  FragmentSource src{frames, 2, 2, 0, rot, tr, {}, {}, {}};
  for (int bits : {10, 16}) {
    auto bytes = encode_fragment(src, CodecOptions{14, bits});
    ASSERT_TRUE(bytes) << bytes.error().to_string();
    Decoded out = make_output(src);
    ASSERT_TRUE(decode_fragment(*bytes, out.view));
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& v : tr) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
    const float range = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    const float tol = signcom::test::codec_position(range, bits, 200.0f);
    for (std::size_t i = 0; i < tr.size(); ++i) {
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.translations[i][k], tr[i][k], tol) << i;
    }
  }
}

TEST(FragmentCodec, MarkersKeepValidityAndValues) {
  const std::uint32_t frames = 100;
  const std::uint16_t markers = 43;
  auto pos = smooth_positions(frames, markers, 3.0f);
  std::vector<std::uint8_t> valid(pos.size(), 1);
  std::mt19937 rng(7);
  for (std::size_t i = 0; i < valid.size(); ++i) {
    if (rng() % 10 == 0) {
      valid[i] = 0;
      pos[i] = glm::vec3(0.0f);  // what importers write for invalid samples
    }
  }
  // One marker invalid throughout, one gap at the start and one at the end.
  for (std::uint32_t f = 0; f < frames; ++f) valid[std::size_t{f} * markers + 5] = 0;
  for (std::uint32_t f = 0; f < 10; ++f) valid[std::size_t{f} * markers + 6] = 0;
  for (std::uint32_t f = 90; f < frames; ++f) valid[std::size_t{f} * markers + 7] = 0;
  FragmentSource src{frames, 0, 0, markers, {}, {}, pos, valid, {}};
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (!valid[i]) continue;
    lo = glm::min(lo, pos[i]);
    hi = glm::max(hi, pos[i]);
  }
  const float range = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  // marker_step 0: quantised over the range; 0.01: an absolute step (error <= step / 2 per axis).
  for (float step : {0.0f, 0.01f}) {
    CodecOptions options{14, 16};
    options.marker_step = step;
    auto bytes = encode_fragment(src, options);
    ASSERT_TRUE(bytes) << bytes.error().to_string();
    Decoded out = make_output(src);
    auto ok = decode_fragment(*bytes, out.view);
    ASSERT_TRUE(ok) << ok.error().to_string();
    EXPECT_EQ(out.valid, valid);
    const float tol = step > 0.0f ? 0.5f * step * 1.0001f + 4e-7f * 200.0f
                                  : signcom::test::codec_position(range, 16, 200.0f);
    for (std::size_t i = 0; i < pos.size(); ++i) {
      if (!valid[i]) continue;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.markers[i][k], pos[i][k], tol) << step << " " << i;
    }
  }
}

std::vector<std::byte> sample_payload(std::uint32_t frames = 64) {
  static const auto rot = smooth_rotations(256, 4);
  static const auto tr = smooth_positions(256, 1, 100.0f);
  static const auto mk = smooth_positions(256, 5, 3.0f);
  static const std::vector<std::uint8_t> valid(256 * 5, 1);
  FragmentSource src{frames, 4, 1, 5, rot, tr, mk, valid, {}};
  return encode_fragment(src, CodecOptions{}).value();
}

Decoded sample_output(std::uint32_t frames = 64) {
  static const auto rot = smooth_rotations(256, 4);
  static const auto tr = smooth_positions(256, 1, 100.0f);
  static const auto mk = smooth_positions(256, 5, 3.0f);
  FragmentSource src{frames, 4, 1, 5, rot, tr, mk, {}, {}};
  return make_output(src);
}

TEST(FragmentCodec, AllPartTypesInOnePayload) {
  const auto bytes = sample_payload();
  Decoded out = sample_output();
  auto ok = decode_fragment(bytes, out.view);
  ASSERT_TRUE(ok) << ok.error().to_string();
}

TEST(FragmentCodec, CountMismatchIsRefused) {
  const auto bytes = sample_payload();
  Decoded out = sample_output(63);
  auto ok = decode_fragment(bytes, out.view);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::mismatch);
  Decoded other = sample_output();
  other.view.joint_count = 3;
  ok = decode_fragment(bytes, other.view);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::mismatch);
}

TEST(FragmentCodec, TruncationIsRefusedAtEveryLength) {
  const auto bytes = sample_payload();
  Decoded out = sample_output();
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto ok = decode_fragment(std::span(bytes).first(n), out.view);
    ASSERT_FALSE(ok) << n;
    // Inside a Draco section a shorter buffer is first seen as a short section by our own checks.
    EXPECT_EQ(ok.error().code, ErrorCode::truncated) << n << ": " << ok.error().to_string();
  }
  auto longer = bytes;
  longer.push_back(std::byte{0});
  EXPECT_FALSE(decode_fragment(longer, out.view));
}

TEST(FragmentCodec, BadMagicAndVersion) {
  auto bytes = sample_payload();
  Decoded out = sample_output();
  auto bad = bytes;
  bad[0] = std::byte{'X'};
  auto ok = decode_fragment(bad, out.view);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::bad_magic);
  bad = bytes;
  bad[4] = std::byte{9};
  ok = decode_fragment(bad, out.view);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::bad_version);
}

TEST(FragmentCodec, CorruptDracoSectionIsDecodeError) {
  auto bytes = sample_payload();
  Decoded out = sample_output();
  // Find the first Draco section and break its magic.
  const char* draco = "DRACO";
  auto it = std::search(bytes.begin(), bytes.end(), reinterpret_cast<const std::byte*>(draco),
                        reinterpret_cast<const std::byte*>(draco) + 5);
  ASSERT_NE(it, bytes.end());
  *it = std::byte{'X'};
  auto ok = decode_fragment(bytes, out.view);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::decode);
}

// Thousands of randomly mutated payloads (bit flips, byte overwrites, insertions, deletions):
// the decoder must return, never crash (run under the ASan preset to catch overruns).
TEST(FragmentCodec, RandomMutationsNeverCrash) {
  const auto bytes = sample_payload();
  Decoded out = sample_output();
  std::mt19937 rng(1234);
  int refused = 0;
  constexpr int kRounds = 4000;
  for (int round = 0; round < kRounds; ++round) {
    auto m = bytes;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t pos = rng() % m.size();
      switch (rng() % 4) {
        case 0:
          m[pos] ^= std::byte{static_cast<unsigned char>(1u << (rng() % 8))};
          break;
        case 1:
          m[pos] = std::byte{static_cast<unsigned char>(rng())};
          break;
        case 2:
          m.insert(m.begin() + static_cast<std::ptrdiff_t>(pos),
                   std::byte{static_cast<unsigned char>(rng())});
          break;
        default:
          if (m.size() > 1) m.erase(m.begin() + static_cast<std::ptrdiff_t>(pos));
          break;
      }
    }
    if (!decode_fragment(m, out.view)) ++refused;
  }
  // Most mutations must be caught (some only change values inside valid ranges).
  EXPECT_GT(refused, kRounds / 4);
  // Purely random bytes, with and without a valid header prefix.
  for (int round = 0; round < 2000; ++round) {
    std::vector<std::byte> m(rng() % 600);
    for (auto& b : m) b = std::byte{static_cast<unsigned char>(rng())};
    if (round % 2 == 0 && m.size() > 40) std::memcpy(m.data(), bytes.data(), 40);
    (void)decode_fragment(m, out.view);
  }
}

// A range wider than 2^position_bits - 1 steps: the step grows to fit it (range-based).
TEST(FragmentCodec, MarkerStepGrowsForWideRanges) {
  const std::uint32_t frames = 64;
  const auto pos = smooth_positions(frames, 3, 3000.0f);  // thousands of steps of 0.1
  FragmentSource src{frames, 0, 0, 3, {}, {}, pos, {}, {}};
  CodecOptions options{14, 8};
  options.marker_step = 0.1f;
  auto bytes = encode_fragment(src, options);
  ASSERT_TRUE(bytes) << bytes.error().to_string();
  Decoded out = make_output(src);
  ASSERT_TRUE(decode_fragment(*bytes, out.view));
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& v : pos) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  const float range = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const float tol = signcom::test::codec_position(range, 8, 3000.0f);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.markers[i][k], pos[i][k], tol) << i;
  }
}

// Values on the step's grid come back exactly (up to the float product origin + level * step).
TEST(FragmentCodec, MarkersOnTheStepGridStayExact) {
  const std::uint32_t frames = 32;
  std::vector<glm::vec3> pos(std::size_t{frames} * 4);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    pos[i] = glm::vec3(static_cast<float>(i % 7) - 3.0f, 1500.0f + static_cast<float>(i % 5),
                       200.0f + static_cast<float>(i / 4)) *
             0.1f;
  }
  FragmentSource src{frames, 0, 0, 4, {}, {}, pos, {}, {}};
  auto bytes = encode_fragment(src, CodecOptions{});
  ASSERT_TRUE(bytes) << bytes.error().to_string();
  EXPECT_EQ(std::to_integer<int>((*bytes)[4]), signcom::pack::codec::kVersion);
  Decoded out = make_output(src);
  ASSERT_TRUE(decode_fragment(*bytes, out.view));
  for (std::size_t i = 0; i < pos.size(); ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.markers[i][k], pos[i][k], 1e-4f) << i;
  }
}

// The fast path (our reader of Draco's symbol stream) and Draco's own point-cloud decoder give the
// same values: marking every section's attribute with unique id 1 (Draco metadata the fast path
// does not accept) sends each section through Draco's decoder. Both symbol codings are covered
// (tagged: rotations by default; raw: smallest_symbols and the markers).
TEST(FragmentCodec, FastPathMatchesDracosDecoder) {
  static const auto rot = smooth_rotations(256, 6);
  static const auto tr = smooth_positions(256, 1, 100.0f);
  static const auto mk = smooth_positions(256, 7, 30.0f);
  for (bool smallest : {false, true}) {
    CodecOptions options;
    options.smallest_symbols = smallest;
    FragmentSource src{128, 6, 1, 7, rot, tr, mk, {}, {}};
    const auto bytes = encode_fragment(src, options).value();
    Decoded fast = make_output(src);
    ASSERT_TRUE(decode_fragment(bytes, fast.view));
    auto patched = bytes;
    const char* draco = "DRACO";
    int sections = 0;
    for (auto it = patched.begin();
         (it = std::search(it, patched.end(), reinterpret_cast<const std::byte*>(draco),
                           reinterpret_cast<const std::byte*>(draco) + 5)) != patched.end();
         ++it) {
      // Header (11), point count (4), then attribute decoders, attributes, type, data type,
      // components, normalised, unique id.
      *(it + 11 + 4 + 6) = std::byte{1};
      ++sections;
    }
    EXPECT_EQ(sections, 4);
    Decoded slow = make_output(src);
    auto ok = decode_fragment(patched, slow.view);
    ASSERT_TRUE(ok) << ok.error().to_string();
    EXPECT_EQ(0, std::memcmp(fast.rotations.data(), slow.rotations.data(),
                             fast.rotations.size() * sizeof(glm::quat)));
    EXPECT_EQ(0, std::memcmp(fast.translations.data(), slow.translations.data(),
                             fast.translations.size() * sizeof(glm::vec3)));
    EXPECT_EQ(0,
              std::memcmp(fast.markers.data(), slow.markers.data(), fast.markers.size() * sizeof(glm::vec3)));
  }
}

// The version byte gates the common marker channel: read as version 2, a version-3 marker section
// has one channel too many (its point count disagrees); version 1 is refused. Version-2 payloads
// themselves are decoded by the golden pack's tests (tests/unit/pack).
TEST(FragmentCodec, VersionByteGatesTheCommonMarkerChannel) {
  const std::uint32_t frames = 16;
  const auto pos = smooth_positions(frames, 3, 30.0f);
  FragmentSource src{frames, 0, 0, 3, {}, {}, pos, {}, {}};
  auto bytes = encode_fragment(src, CodecOptions{});
  ASSERT_TRUE(bytes);
  Decoded out = make_output(src);
  ASSERT_TRUE(decode_fragment(*bytes, out.view));
  auto v2 = *bytes;
  v2[4] = std::byte{2};
  auto ok = decode_fragment(v2, out.view);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::decode);
  v2[4] = std::byte{1};
  ok = decode_fragment(v2, out.view);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::bad_version);
}

}  // namespace
