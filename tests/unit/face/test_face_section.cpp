// The face section: frozen version-1 bytes, round trip, and parsing arbitrary bytes safely (every
// truncation, every single-byte change, random mutations) with the documented error codes.

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <random>

#include "face_test_model.h"
#include "signcom/face/face_model.h"
#include "signcom/facetrain/face_train.h"

namespace signcom::face {
namespace {

// The smallest model: markers "A" (reference) and "B", blendshape "w", one basis vector.
FaceModel tiny_model() {
  FaceModel m;
  m.marker_names = {"A", "B"};
  m.reference_marker = 0;
  m.blendshape_names = {"w"};
  m.marker_template = {0, 0, 0, 1, 2, 3};
  m.fit_weights = {1.0f, 0.5f};
  m.conditioning = {0.5f, 0};
  m.input_mean = {1, 2, 3};
  m.input_scale = {2, 2, 2};
  m.output_mean = {0.25f};
  m.output_scale = {0.5f};
  m.kernel = {1.5f, 1.0f, 0.125f};
  m.basis_count = 1;
  m.basis = {0.5f, -0.5f, 1.0f};
  m.alpha = {2.0f};
  return m;
}

// write_face_section(tiny_model()) as of format version 1 (docs/face.md).
constexpr std::uint8_t kTinyV1[] = {
    'S', 'C', 'F', 'M', 1, 0, 0, 0,                                          // magic, version
    2, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 3, 0, 0, 0, 1, 0, 0, 0,              // N, reference, K, d, M
    0x00, 0x00, 0xc0, 0x3f, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x3e,  // l, s2, sn2
    0x00, 0x00, 0x00, 0x3f, 0, 0, 0, 0, 0, 0, 0, 0,                          // swap ratio, swap neighbours,
                                                                             // linear rows
    1, 'A', 1, 'B', 1, 'w',                                                  // names
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,                                      // template A
    0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x40, 0x40,  // template B
    0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x3f,                          // fit weights
    0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x40, 0x40,  // input mean
    0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x40,  // input scale
    0x00, 0x00, 0x80, 0x3e, 0x00, 0x00, 0x00, 0x3f,                          // output mean, output scale
    0x00, 0x00, 0x00, 0x3f, 0x00, 0x00, 0x00, 0xbf, 0x00, 0x00, 0x80, 0x3f,  // basis
    0x00, 0x00, 0x00, 0x40,                                                  // alpha
};

std::span<const std::byte> as_bytes(const std::vector<std::byte>& v) {
  return v;
}

TEST(FaceSection, WriterMatchesTheFrozenVersion1Bytes) {
  const std::vector<std::byte> blob = facetrain::write_face_section(tiny_model());
  ASSERT_EQ(blob.size(), sizeof(kTinyV1));
  EXPECT_EQ(std::memcmp(blob.data(), kTinyV1, sizeof(kTinyV1)), 0);
  const auto parsed = parse_face_section(std::as_bytes(std::span(kTinyV1)));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().to_string();
  EXPECT_EQ(parsed->marker_names, tiny_model().marker_names);
  EXPECT_EQ(parsed->alpha, tiny_model().alpha);
  EXPECT_EQ(parsed->kernel.noise_variance, 0.125f);
}

TEST(FaceSection, RoundTripOfALargeModel) {
  FaceModel m = test::random_face_model(200, 52, 3);
  m.linear.assign((m.feature_dim() + 1) * 52, 0.25f);
  const auto parsed = parse_face_section(as_bytes(facetrain::write_face_section(m)));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().to_string();
  EXPECT_EQ(parsed->marker_names, m.marker_names);
  EXPECT_EQ(parsed->blendshape_names, m.blendshape_names);
  EXPECT_EQ(parsed->marker_template, m.marker_template);
  EXPECT_EQ(parsed->basis, m.basis);
  EXPECT_EQ(parsed->alpha, m.alpha);
  EXPECT_EQ(parsed->input_scale, m.input_scale);
  EXPECT_EQ(parsed->basis_count, 200u);
  EXPECT_EQ(parsed->linear, m.linear);
}

TEST(FaceSection, EveryTruncationIsATruncatedError) {
  const std::vector<std::byte> blob = facetrain::write_face_section(test::random_face_model(5, 4, 1));
  for (std::size_t n = 0; n < blob.size(); ++n) {
    const auto r = parse_face_section(std::span(blob.data(), n));
    ASSERT_FALSE(r.has_value()) << n;
    EXPECT_EQ(r.error().code, ErrorCode::truncated) << n << ": " << r.error().to_string();
    EXPECT_TRUE(r.error().where.starts_with("face section@byte ")) << r.error().where;
  }
}

TEST(FaceSection, HeaderErrorsHaveTheirCodesAndOffsets) {
  std::vector<std::byte> blob = facetrain::write_face_section(tiny_model());
  auto with = [&](std::size_t at, std::uint8_t v) {
    std::vector<std::byte> b = blob;
    b[at] = std::byte{v};
    return parse_face_section(b);
  };
  EXPECT_EQ(with(0, 'X').error().code, ErrorCode::bad_magic);
  const auto version = with(4, 2);
  EXPECT_EQ(version.error().code, ErrorCode::bad_version);
  EXPECT_EQ(version.error().where, "face section@byte 4");
  EXPECT_EQ(with(11, 0xff).error().code, ErrorCode::bad_value);  // 2^24 + 2 markers
  EXPECT_EQ(with(12, 5).error().code, ErrorCode::bad_value);     // reference >= N
  EXPECT_EQ(with(20, 4).error().code, ErrorCode::bad_value);     // d != 3 (N - 1)
  EXPECT_EQ(with(25, 0xff).error().code, ErrorCode::truncated);  // M = 65281: arrays do not fit
  EXPECT_EQ(with(27, 0x7f).error().code, ErrorCode::bad_value);  // M over the limit
  EXPECT_EQ(with(55, 'A').error().code, ErrorCode::bad_value);   // marker names "A", "A"
  EXPECT_EQ(with(48, 5).error().code, ErrorCode::bad_value);     // linear rows not 0 or d + 1
  // A NaN in the basis.
  std::vector<std::byte> nan = blob;
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(std::numeric_limits<float>::quiet_NaN());
  for (int i = 0; i < 4; ++i)
    nan[nan.size() - 16 + static_cast<std::size_t>(i)] =
        std::byte(static_cast<std::uint8_t>(bits >> (8 * i)));
  EXPECT_EQ(parse_face_section(nan).error().code, ErrorCode::bad_value);
  // A zero output scale.
  std::vector<std::byte> zero = blob;
  for (int i = 0; i < 4; ++i) zero[zero.size() - 20 + static_cast<std::size_t>(i)] = std::byte{0};
  EXPECT_EQ(parse_face_section(zero).error().code, ErrorCode::bad_value);
  std::vector<std::byte> extra = blob;
  extra.push_back(std::byte{0});
  const auto tail = parse_face_section(extra);
  EXPECT_EQ(tail.error().code, ErrorCode::mismatch);
  EXPECT_EQ(tail.error().where, "face section@byte " + std::to_string(blob.size()));
}

TEST(FaceSection, MutatedBytesNeverCrash) {
  const std::vector<std::byte> blob = facetrain::write_face_section(test::random_face_model(6, 5, 2));
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < blob.size(); ++i)
    for (int v : {0x00, 0x01, 0x7f, 0x80, 0xff}) {
      std::vector<std::byte> b = blob;
      b[i] = std::byte(static_cast<std::uint8_t>(v));
      const auto r = parse_face_section(b);
      if (r) {
        ++accepted;
        EXPECT_TRUE(validate_face_model(*r).has_value());
      }
    }
  std::mt19937 rng(99);
  for (int it = 0; it < 3000; ++it) {
    std::vector<std::byte> b = blob;
    const int changes = 1 + static_cast<int>(rng() % 8);
    for (int c = 0; c < changes; ++c) b[rng() % b.size()] = std::byte(static_cast<std::uint8_t>(rng()));
    if (rng() % 4 == 0) b.resize(rng() % (b.size() + 1));
    const auto r = parse_face_section(b);
    if (r) {
      EXPECT_TRUE(validate_face_model(*r).has_value());
    }
  }
  EXPECT_GT(accepted, 0u);  // changes inside float arrays are still valid models
}

}  // namespace
}  // namespace signcom::face
