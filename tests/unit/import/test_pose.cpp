// Tests of the pose-format (.pose) reader on the committed real signers' files (version 0.1: the
// sgg signs and pose-format's own mediapipe.pose; version 0.2: the fingerspelling lexicon), on small
// files built here byte by byte, and on truncated and corrupted copies of the real files.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "signcom/import/pose.h"

namespace signcom::import {
namespace {

const std::filesystem::path kSource(SIGNCOM_SOURCE_DIR);
const std::filesystem::path kSgg = kSource / "assets/lexicon/sgg";
const std::filesystem::path kFingerspelling = kSource / "assets/lexicon/fingerspelling";
const std::filesystem::path kMediapipe = std::filesystem::path(SIGNCOM_TEST_DATA) / "pose/mediapipe.pose";
// The letter A of the fingerspelling lexicon (index.csv).
const std::filesystem::path kLetterA = kFingerspelling / "ase/fs-stse28e9ac023b0e29ca0a3acc12dc46540.pose";

std::vector<std::byte> read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(chars.size());
  std::transform(chars.begin(), chars.end(), out.begin(), [](char c) { return static_cast<std::byte>(c); });
  return out;
}

// The byte offset N of an error's "<source>@byte N", or -1 when `where` has none.
long long error_offset(const Error& e) {
  const auto at = e.where.rfind("@byte ");
  if (at == std::string::npos) return -1;
  return std::strtoll(e.where.c_str() + at + 6, nullptr, 10);
}

// ---------------------------------------------------------------------------------------------------
// The real files. Expected values from the independent reader pose-format 0.15.0 (PyPI):
//   p = Pose.read(open(path, "rb").read()); p.header.components[i].name / .format / len(.points)
//   p.body.fps, p.body.data.shape; p.body.data.data[f, 0, k] (the stored values, under the mask of
//   confidence-0 points) and p.body.confidence[f, 0, k].

struct ComponentFact {
  const char* name;
  std::uint32_t points, limbs, colors;
  const char* first_point_name;
};

struct SampleFact {
  std::uint32_t frame, point;
  float x, y, z, c;
};

const ComponentFact kHolistic178[] = {{"POSE_LANDMARKS", 8, 8, 1, "LEFT_SHOULDER"},
                                      {"FACE_LANDMARKS", 128, 196, 1, "0"},
                                      {"LEFT_HAND_LANDMARKS", 21, 21, 21, "WRIST"},
                                      {"RIGHT_HAND_LANDMARKS", 21, 21, 21, "WRIST"}};
const ComponentFact kHolistic586[] = {{"POSE_LANDMARKS", 33, 35, 1, "NOSE"},
                                      {"FACE_LANDMARKS", 478, 2564, 1, "0"},
                                      {"LEFT_HAND_LANDMARKS", 21, 21, 21, "WRIST"},
                                      {"RIGHT_HAND_LANDMARKS", 21, 21, 21, "WRIST"},
                                      {"POSE_WORLD_LANDMARKS", 33, 35, 1, "NOSE"}};

// The header's components against the facts, in order, with their first points counted up.
void expect_components(const PoseFile& pose, std::span<const ComponentFact> facts) {
  ASSERT_EQ(pose.components.size(), facts.size());
  std::uint32_t first = 0;
  for (std::size_t i = 0; i < facts.size(); ++i) {
    const PoseComponent& c = pose.components[i];
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.name, facts[i].name);
    EXPECT_EQ(c.format, "XYZC");
    EXPECT_EQ(c.points.size(), facts[i].points);
    EXPECT_EQ(c.limbs.size(), facts[i].limbs);
    EXPECT_EQ(c.colors.size(), facts[i].colors);
    EXPECT_EQ(c.points.front(), facts[i].first_point_name);
    EXPECT_EQ(c.first_point, first);
    first += facts[i].points;
  }
}

// Stored values and confidences of person 0, bit for bit.
void expect_samples(const PoseFile& pose, std::span<const SampleFact> samples) {
  for (const SampleFact& s : samples) {
    EXPECT_EQ(pose.point(s.frame, 0, s.point), glm::vec3(s.x, s.y, s.z)) << s.frame << " " << s.point;
    EXPECT_EQ(pose.point_confidence(s.frame, 0, s.point), s.c) << s.frame << " " << s.point;
  }
}

TEST(PoseRealFiles, SggEssenIsVersion01) {
  auto pose = read_pose_file(kSgg / "essen.pose");
  ASSERT_TRUE(pose) << pose.error().to_string();
  EXPECT_EQ(pose->version, 0.1f);
  EXPECT_EQ(pose->width, 640);
  EXPECT_EQ(pose->height, 480);
  EXPECT_EQ(pose->depth, 640);
  EXPECT_EQ(pose->fps, 24.0f);
  EXPECT_EQ(pose->frame_count, 73u);
  EXPECT_EQ(pose->people_count, 1u);
  EXPECT_EQ(pose->dims, 3u);
  EXPECT_EQ(pose->point_count, 178u);
  expect_components(*pose, kHolistic178);
  EXPECT_EQ(pose->data.size(), std::size_t{73} * 178 * 3);
  EXPECT_EQ(pose->confidence.size(), std::size_t{73} * 178);
  const SampleFact samples[] = {
      {0, 0, 414.33599853515625f, 233.2265625f, -0.4097636342048645f, 0.9990723133087158f},
      {10, 5, 232.5902099609375f, 429.9456481933594f, -0.6545122861862183f, 0.7163496613502502f},
      {72, 177, 0.0f, 0.0f, 0.0f, 0.0f},
  };
  expect_samples(*pose, samples);
  ASSERT_NE(pose->find("RIGHT_HAND_LANDMARKS"), nullptr);
  EXPECT_EQ(pose->find("RIGHT_HAND_LANDMARKS")->first_point, 157u);
  EXPECT_EQ(pose->find("POSE_WORLD_LANDMARKS"), nullptr);
}

TEST(PoseRealFiles, FingerspellingAIsVersion02) {
  auto pose = read_pose_file(kLetterA);
  ASSERT_TRUE(pose) << pose.error().to_string();
  EXPECT_EQ(pose->version, 0.2f);
  EXPECT_EQ(pose->width, 500);
  EXPECT_EQ(pose->height, 500);
  EXPECT_EQ(pose->depth, 0);
  EXPECT_EQ(pose->fps, 25.0f);
  EXPECT_EQ(pose->frame_count, 21u);
  EXPECT_EQ(pose->people_count, 1u);
  EXPECT_EQ(pose->dims, 3u);
  EXPECT_EQ(pose->point_count, 586u);
  expect_components(*pose, kHolistic586);
  const SampleFact samples[] = {
      {0, 0, 246.2835693359375f, 131.634033203125f, 248.95916748046875f, 0.9978957176208496f},
      {10, 5, 222.01840209960938f, 117.17337036132812f, 249.185791015625f, 0.9984690546989441f},
      {20, 585, -144.77490234375f, 356.9873962402344f, 250.43389892578125f, 0.0011045570718124509f},
  };
  expect_samples(*pose, samples);
  // The lexicon's left hand is zeroed: every point stored as 0 with confidence 0.
  const PoseComponent* left = pose->find("LEFT_HAND_LANDMARKS");
  ASSERT_NE(left, nullptr);
  for (std::uint32_t f = 0; f < pose->frame_count; ++f) {
    for (std::uint32_t k = left->first_point; k < left->first_point + 21; ++k) {
      EXPECT_EQ(pose->point(f, 0, k), glm::vec3(0.0f));
      EXPECT_EQ(pose->point_confidence(f, 0, k), 0.0f);
    }
  }
}

TEST(PoseRealFiles, MediapipeKeepsMaskedValues) {
  auto pose = read_pose_file(kMediapipe);
  ASSERT_TRUE(pose) << pose.error().to_string();
  EXPECT_EQ(pose->version, 0.1f);
  EXPECT_EQ(pose->width, 1250);
  EXPECT_EQ(pose->height, 1250);
  EXPECT_EQ(pose->depth, 640);
  EXPECT_EQ(pose->fps, 24.0f);
  EXPECT_EQ(pose->frame_count, 170u);
  EXPECT_EQ(pose->point_count, 178u);
  ASSERT_EQ(pose->components.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(pose->components[i].name, kHolistic178[i].name);
  const SampleFact samples[] = {
      {0, 0, 879.718505859375f, 651.095703125f, 624.68603515625f, 0.9978147745132446f},
      {10, 5, 473.1816711425781f, 883.8413696289062f, 625.5906372070312f, 1.0f},
      // pose-format masks this point (confidence 0); the stored value stays.
      {169, 177, 625.0f, 625.0f, 625.0f, 0.0f},
  };
  expect_samples(*pose, samples);
}

// Every file the two lexicon indexes list reads, with the version and layout of its lexicon.
TEST(PoseRealFiles, EveryLexiconFileReads) {
  struct Lexicon {
    std::filesystem::path dir;
    float version;
    std::uint32_t points;
    std::size_t rows;
  };
  for (const Lexicon& lex : {Lexicon{kSgg, 0.1f, 178, 4}, Lexicon{kFingerspelling, 0.2f, 586, 26}}) {
    std::ifstream index(lex.dir / "index.csv");
    ASSERT_TRUE(index) << lex.dir;
    std::string line;
    std::getline(index, line);
    EXPECT_EQ(line, "path,spoken_language,signed_language,start,end,words,glosses,priority");
    std::size_t rows = 0;
    while (std::getline(index, line)) {
      if (line.empty()) continue;
      ++rows;
      const std::filesystem::path path = lex.dir / line.substr(0, line.find(','));
      SCOPED_TRACE(path.string());
      auto pose = read_pose_file(path);
      ASSERT_TRUE(pose) << pose.error().to_string();
      EXPECT_EQ(pose->version, lex.version);
      EXPECT_EQ(pose->point_count, lex.points);
      EXPECT_GE(pose->frame_count, 20u);
      EXPECT_LE(pose->frame_count, 73u);
      EXPECT_TRUE(pose->fps == 24.0f || pose->fps == 25.0f) << pose->fps;
    }
    EXPECT_EQ(rows, lex.rows) << lex.dir;
  }
}

TEST(PoseFileIo, MissingFileIsAnIoError) {
  auto pose = read_pose_file(kSgg / "no-such-sign.pose");
  ASSERT_FALSE(pose);
  EXPECT_EQ(pose.error().code, ErrorCode::io);
}

// ---------------------------------------------------------------------------------------------------
// Small files built here.

struct BuiltComponent {
  std::string name, format;
  std::vector<std::string> points;
  std::vector<std::pair<std::uint16_t, std::uint16_t>> limbs;
  std::uint16_t colors = 0;
};

class Builder {
 public:
  void u16(std::uint32_t v) {
    bytes.push_back(static_cast<std::byte>(v & 0xff));
    bytes.push_back(static_cast<std::byte>((v >> 8) & 0xff));
  }
  void u32(std::uint32_t v) {
    u16(v & 0xffff);
    u16(v >> 16);
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void str(const std::string& s) {
    u16(static_cast<std::uint32_t>(s.size()));
    for (char c : s) bytes.push_back(static_cast<std::byte>(c));
  }
  void header(float version, const std::vector<BuiltComponent>& components) {
    f32(version);
    u16(640);
    u16(480);
    u16(0);
    u16(static_cast<std::uint32_t>(components.size()));
    for (const auto& c : components) {
      str(c.name);
      str(c.format);
      u16(static_cast<std::uint32_t>(c.points.size()));
      u16(static_cast<std::uint32_t>(c.limbs.size()));
      u16(c.colors);
      for (const auto& p : c.points) str(p);
      for (const auto& [a, b] : c.limbs) {
        u16(a);
        u16(b);
      }
      for (std::uint32_t i = 0; i < c.colors * 3u; ++i) u16(i);
    }
  }
  // Coordinates value(f, k, d) = f * 100 + k * 10 + d, confidences (f + k) / 10.
  void body(std::uint32_t frames, std::uint32_t points, std::uint32_t dims) {
    for (std::uint32_t f = 0; f < frames; ++f)
      for (std::uint32_t k = 0; k < points; ++k)
        for (std::uint32_t d = 0; d < dims; ++d) f32(static_cast<float>(f * 100 + k * 10 + d));
    for (std::uint32_t f = 0; f < frames; ++f)
      for (std::uint32_t k = 0; k < points; ++k) f32(static_cast<float>(f + k) / 10.0f);
  }

  std::vector<std::byte> bytes;
};

const std::vector<BuiltComponent> kTwoComponents = {
    {"BODY", "XYZC", {"A", "B", "C"}, {{0, 1}, {1, 2}}, 1},
    {"HAND", "XYZC", {"W"}, {}, 0},
};

std::vector<std::byte> small_v02(std::uint32_t frames = 3, std::uint32_t stored_frames = 3) {
  Builder b;
  b.header(0.2f, kTwoComponents);
  b.f32(30.0f);
  b.u32(stored_frames);
  b.u16(1);
  b.body(frames, 4, 3);
  return b.bytes;
}

std::vector<std::byte> small_v01(std::uint32_t frames = 3, std::uint32_t stored_frames = 3) {
  Builder b;
  b.header(0.1f, kTwoComponents);
  b.u16(24);
  b.u16(stored_frames);
  b.u16(1);
  b.body(frames, 4, 3);
  return b.bytes;
}

void expect_values(const PoseFile& pose, std::uint32_t frames) {
  ASSERT_EQ(pose.frame_count, frames);
  ASSERT_EQ(pose.point_count, 4u);
  for (std::uint32_t f = 0; f < frames; ++f) {
    for (std::uint32_t k = 0; k < 4; ++k) {
      const float base = static_cast<float>(f * 100 + k * 10);
      EXPECT_EQ(pose.point(f, 0, k), glm::vec3(base, base + 1, base + 2));
      EXPECT_EQ(pose.point_confidence(f, 0, k), static_cast<float>(f + k) / 10.0f);
    }
  }
}

TEST(PoseBuilt, Version02) {
  auto pose = read_pose(small_v02(), "small.pose");
  ASSERT_TRUE(pose) << pose.error().to_string();
  EXPECT_EQ(pose->fps, 30.0f);
  ASSERT_EQ(pose->components.size(), 2u);
  EXPECT_EQ(pose->components[1].first_point, 3u);
  ASSERT_EQ(pose->components[0].limbs.size(), 2u);
  EXPECT_EQ(pose->components[0].limbs[1].from, 1);
  EXPECT_EQ(pose->components[0].limbs[1].to, 2);
  ASSERT_EQ(pose->components[0].colors.size(), 1u);
  EXPECT_EQ(pose->components[0].colors[0].b, 2);
  expect_values(*pose, 3);
}

TEST(PoseBuilt, Version01TakesTheFrameCountFromTheBytes) {
  auto pose = read_pose(small_v01(), "small.pose");
  ASSERT_TRUE(pose) << pose.error().to_string();
  EXPECT_EQ(pose->fps, 24.0f);
  expect_values(*pose, 3);
  // pose-format's 0.1 writer stores 0 from 65535 frames on: the bytes decide.
  auto unknown = read_pose(small_v01(3, 0), "small.pose");
  ASSERT_TRUE(unknown) << unknown.error().to_string();
  expect_values(*unknown, 3);
}

TEST(PoseBuilt, TwoDimensionalPoints) {
  Builder b;
  b.header(0.2f, {{"OPENPOSE", "XYC", {"NOSE", "NECK"}, {{0, 1}}, 0}});
  b.f32(25.0f);
  b.u32(2);
  b.u16(1);
  b.body(2, 2, 2);
  auto pose = read_pose(b.bytes, "xy.pose");
  ASSERT_TRUE(pose) << pose.error().to_string();
  EXPECT_EQ(pose->dims, 2u);
  EXPECT_EQ(pose->point(1, 0, 1), glm::vec3(110.0f, 111.0f, 0.0f));
  EXPECT_EQ(pose->point_confidence(1, 0, 1), 0.2f);
}

TEST(PoseBuilt, ZeroFramesIsAnEmptyBody) {
  auto v2 = read_pose(small_v02(0, 0), "empty.pose");
  ASSERT_TRUE(v2) << v2.error().to_string();
  EXPECT_EQ(v2->frame_count, 0u);
  EXPECT_TRUE(v2->data.empty());
  auto v1 = read_pose(small_v01(0, 0), "empty.pose");
  ASSERT_TRUE(v1) << v1.error().to_string();
  EXPECT_EQ(v1->frame_count, 0u);
}

void expect_error(const Result<PoseFile>& pose, ErrorCode code, long long at = -2) {
  ASSERT_FALSE(pose);
  EXPECT_EQ(pose.error().code, code) << pose.error().to_string();
  EXPECT_NE(pose.error().where.find("built.pose@byte "), std::string::npos) << pose.error().where;
  if (at != -2) {
    EXPECT_EQ(error_offset(pose.error()), at) << pose.error().to_string();
  }
}

TEST(PoseBuilt, GarbledVersionIsBadVersion) {
  for (float v : {0.0f, 0.3f, 1.0f, -0.1f, 0.15f, std::numeric_limits<float>::quiet_NaN(),
                  std::numeric_limits<float>::infinity()}) {
    std::vector<std::byte> bytes = small_v02();
    const auto bits = std::bit_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) bytes[i] = static_cast<std::byte>((bits >> (8 * i)) & 0xff);
    SCOPED_TRACE(v);
    expect_error(read_pose(bytes, "built.pose"), ErrorCode::bad_version, 0);
  }
  std::vector<std::byte> text(16, std::byte{'x'});
  expect_error(read_pose(text, "built.pose"), ErrorCode::bad_version, 0);
}

TEST(PoseBuilt, UnknownPointFormatIsUnsupported) {
  for (const char* format : {"XYZW", "XY", "", "XYZZC", "xyzc"}) {
    Builder b;
    b.header(0.2f, {{"BODY", format, {"A"}, {}, 0}});
    b.f32(25.0f);
    b.u32(0);
    b.u16(1);
    SCOPED_TRACE(format);
    // The error points at the format string, after the version, dimensions, count and name.
    expect_error(read_pose(b.bytes, "built.pose"), ErrorCode::unsupported, 4 + 6 + 2 + 6);
  }
}

TEST(PoseBuilt, MixedDimensionsAreUnsupported) {
  Builder b;
  b.header(0.2f, {{"BODY", "XYZC", {"A"}, {}, 0}, {"HAND", "XYC", {"W"}, {}, 0}});
  b.f32(25.0f);
  b.u32(0);
  b.u16(1);
  expect_error(read_pose(b.bytes, "built.pose"), ErrorCode::unsupported);
}

TEST(PoseBuilt, AbsurdCountsAreRefused) {
  {
    Builder b;  // no components
    b.header(0.2f, {});
    expect_error(read_pose(b.bytes, "built.pose"), ErrorCode::bad_value, 10);
  }
  {
    Builder b;  // 65535 components
    b.f32(0.2f);
    for (std::uint32_t v : {1u, 1u, 1u, 0xffffu}) b.u16(v);
    expect_error(read_pose(b.bytes, "built.pose"), ErrorCode::bad_value, 10);
  }
  {
    Builder b;  // a component announcing 65535 points, limbs and colours in a few bytes
    b.f32(0.2f);
    for (std::uint32_t v : {1u, 1u, 1u, 1u}) b.u16(v);
    b.str("BODY");
    b.str("XYZC");
    for (std::uint32_t v : {0xffffu, 0xffffu, 0xffffu}) b.u16(v);
    b.str("A");
    expect_error(read_pose(b.bytes, "built.pose"), ErrorCode::truncated, 24);
  }
  {
    Builder b;  // 0 points
    b.header(0.2f, {{"BODY", "XYZC", {}, {}, 0}});
    expect_error(read_pose(b.bytes, "built.pose"), ErrorCode::bad_value);
  }
  {
    Builder b;  // a limb past the component's points
    b.header(0.2f, {{"BODY", "XYZC", {"A", "B"}, {{0, 2}}, 0}});
    expect_error(read_pose(b.bytes, "built.pose"), ErrorCode::out_of_bounds);
  }
  const std::size_t body_at = small_v02(0, 0).size() - 10;
  for (std::uint32_t frames : {4u, 1000u, 0xffffffffu}) {  // more frames than bytes (3 stored)
    SCOPED_TRACE(frames);
    expect_error(read_pose(small_v02(3, frames), "built.pose"), ErrorCode::truncated,
                 static_cast<long long>(body_at + 10));
  }
  for (std::uint16_t people : {std::uint16_t{0}, std::uint16_t{65}, std::uint16_t{0xffff}}) {
    std::vector<std::byte> bytes = small_v02();
    bytes[body_at + 8] = static_cast<std::byte>(people & 0xff);
    bytes[body_at + 9] = static_cast<std::byte>(people >> 8);
    SCOPED_TRACE(people);
    expect_error(read_pose(bytes, "built.pose"), ErrorCode::bad_value, static_cast<long long>(body_at + 8));
  }
  for (float fps : {0.0f, -25.0f, 1e6f, std::numeric_limits<float>::quiet_NaN(),
                    std::numeric_limits<float>::infinity()}) {
    std::vector<std::byte> bytes = small_v02();
    const auto bits = std::bit_cast<std::uint32_t>(fps);
    for (int i = 0; i < 4; ++i) bytes[body_at + i] = static_cast<std::byte>((bits >> (8 * i)) & 0xff);
    SCOPED_TRACE(fps);
    expect_error(read_pose(bytes, "built.pose"), ErrorCode::bad_value, static_cast<long long>(body_at));
  }
}

TEST(PoseBuilt, Version01BodyShorterThanAnnouncedIsTruncated) {
  // 2 whole frames where the header announces 3: read as is, the confidences would be coordinates.
  expect_error(read_pose(small_v01(2, 3), "built.pose"), ErrorCode::truncated);
  // A body ending inside a frame.
  std::vector<std::byte> bytes = small_v01(3, 0);
  bytes.resize(bytes.size() - 4);
  expect_error(read_pose(bytes, "built.pose"), ErrorCode::truncated);
}

// ---------------------------------------------------------------------------------------------------
// Truncated and corrupted copies of the real files: a typed error naming the byte, never a crash.

void expect_every_cut_fails(const std::filesystem::path& path) {
  const std::vector<std::byte> whole = read_all(path);
  ASSERT_FALSE(whole.empty()) << path;
  auto full = read_pose(whole, "cut.pose");
  ASSERT_TRUE(full) << full.error().to_string();
  const std::size_t data_bytes = full->data.size() * 4 + full->confidence.size() * 4;
  const std::size_t header_end = whole.size() - data_bytes;  // the body header's last byte included
  std::vector<std::size_t> cuts;
  for (std::size_t n = 0; n < header_end; ++n) cuts.push_back(n);  // every byte of the header
  for (std::size_t i = 0; i < 257; ++i) cuts.push_back(header_end + (data_bytes - 1) * i / 256);
  const std::size_t per_frame = data_bytes / full->frame_count;
  for (std::uint32_t f = 0; f < full->frame_count; ++f) cuts.push_back(header_end + f * per_frame);
  cuts.push_back(whole.size() - 1);
  for (std::size_t n : cuts) {
    auto pose = read_pose(std::span(whole).first(n), "cut.pose");
    ASSERT_FALSE(pose) << path.filename() << " cut at " << n << " of " << whole.size();
    const Error& e = pose.error();
    ASSERT_TRUE(e.code == ErrorCode::truncated || e.code == ErrorCode::bad_version)
        << n << ": " << e.to_string();
    // Only a cut inside the 4-byte version can be read as a bad version: nothing else is.
    if (n >= 4) {
      ASSERT_EQ(e.code, ErrorCode::truncated) << n << ": " << e.to_string();
    }
    const long long at = error_offset(e);
    ASSERT_GE(at, 0) << e.where;
    ASSERT_LE(at, static_cast<long long>(n)) << e.to_string();
  }
}

TEST(PoseRobustness, EveryCutOfSggEssen) {
  expect_every_cut_fails(kSgg / "essen.pose");
}
TEST(PoseRobustness, EveryCutOfFingerspellingA) {
  expect_every_cut_fails(kLetterA);
}

TEST(PoseRobustness, RandomCorruptionOfRealFiles) {
  std::mt19937 rng(20261222);
  for (const auto& path : {kSgg / "kinder.pose", kLetterA, kMediapipe}) {
    const std::vector<std::byte> whole = read_all(path);
    auto full = read_pose(whole, "mutated.pose");
    ASSERT_TRUE(full) << full.error().to_string();
    const std::size_t header_bytes = whole.size() - full->data.size() * 4 - full->confidence.size() * 4;
    int failures = 0;
    for (int round = 0; round < 1500; ++round) {
      std::vector<std::byte> bytes = whole;
      const int flips = 1 + static_cast<int>(rng() % 8);
      for (int i = 0; i < flips; ++i) {
        // Mostly in the header, where every byte is structure; some anywhere.
        const std::size_t span = rng() % 4 == 0 ? bytes.size() : header_bytes;
        bytes[rng() % span] = static_cast<std::byte>(rng() & 0xff);
      }
      if (rng() % 4 == 0) bytes.resize(rng() % bytes.size());
      auto pose = read_pose(bytes, "mutated.pose");
      if (pose) {
        // What reads is self-consistent.
        ASSERT_EQ(pose->data.size(),
                  std::size_t{pose->frame_count} * pose->people_count * pose->point_count * pose->dims);
        ASSERT_EQ(pose->confidence.size(),
                  std::size_t{pose->frame_count} * pose->people_count * pose->point_count);
        std::uint32_t points = 0;
        for (const auto& c : pose->components) points += static_cast<std::uint32_t>(c.points.size());
        ASSERT_EQ(points, pose->point_count);
      } else {
        ++failures;
        const long long at = error_offset(pose.error());
        ASSERT_GE(at, 0) << pose.error().to_string();
        ASSERT_LE(at, static_cast<long long>(bytes.size())) << pose.error().to_string();
      }
    }
    EXPECT_GT(failures, 100) << path;  // the corruption reaches the structure
  }
}

}  // namespace
}  // namespace signcom::import
