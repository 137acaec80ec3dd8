// Tests of the C3D reader on c3d.org sample files (sample01: one trial in four number formats;
// sample02 SGI files whose last parameter record has its offset in the wrong byte order; sample13
// golfswing.c3d with POINT:DATA_START 0; see tests/data/c3d/README.md) and on small files built here
// byte by byte.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/import/c3d.h"
#include "tolerances.h"

namespace signcom::import {
namespace {

const std::filesystem::path kData = std::filesystem::path(SIGNCOM_TEST_DATA) / "c3d";

std::vector<std::byte> read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(chars.size());
  std::transform(chars.begin(), chars.end(), out.begin(), [](char c) { return static_cast<std::byte>(c); });
  return out;
}

// True when every char is printable ASCII: what an error message may hold.
bool printable_ascii(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
}

// The test Python venv (scripts/test-python-env.sh): $SIGNCOM_PYENV, else build/pyenv.
std::filesystem::path test_python() {
  const char* env = std::getenv("SIGNCOM_PYENV");
  const std::filesystem::path venv = env != nullptr && *env != '\0'
                                         ? std::filesystem::path(env)
                                         : std::filesystem::path(SIGNCOM_SOURCE_DIR) / "build/pyenv";
  return venv / "bin/python";
}

// ---------------------------------------------------------------------------------------------------
// The c3d.org sample files.

struct RealFile {
  const char* name;
  C3dProcessor processor;
  bool real;
};

const RealFile kRealFiles[] = {
    {"Eb015pi.c3d", C3dProcessor::intel, false},
    {"Eb015pr.c3d", C3dProcessor::intel, true},
    {"Eb015vr.c3d", C3dProcessor::dec, true},
    {"Eb015sr.c3d", C3dProcessor::mips, true},
};

const char* const kLabels[26] = {"RFT1", "RFT2", "RFT3", "LFT1", "LFT2", "LFT3", "RSK1", "RSK2", "RSK3",
                                 "RSK4", "LSK1", "LSK2", "LSK3", "LSK4", "RTH1", "RTH2", "RTH3", "RTH4",
                                 "LTH1", "LTH2", "LTH3", "LTH4", "PV1",  "PV2",  "PV3",  "pv4"};

// Values from the independent Python reader `c3d` 0.5.2 (PyPI), run on each of the four files:
//   r = c3d.Reader(open("Eb015pi.c3d", "rb")); frames = list(r.read_frames())
//   frames[f][1][m][:4]  ->  x, y, z (mm), residual (low byte of the 4th word times |scale|, -1 invalid)
// It gives the same values (to the float) for all four files. 226 of the 450 x 26 samples are invalid.
struct OracleSample {
  std::uint32_t frame;  // 0-based
  std::uint32_t marker;
  float x, y, z, residual;
};
const OracleSample kOracle[] = {
    {0, 0, 248.58334350585938f, 226.83334350585938f, 37.41666793823242f, 1.3333333730697632f},
    {0, 25, -18.0f, 183.1666717529297f, 947.4166870117188f, 2.0833334922790527f},
    {99, 5, -65.41667175292969f, 430.91668701171875f, 35.0f, 1.0833333730697632f},
    {200, 12, -45.75f, 599.1666870117188f, 272.16668701171875f, 1.1666667461395264f},
    {300, 3, -152.9166717529297f, 1220.5833740234375f, 49.833335876464844f, 0.8333333730697632f},
};
const std::pair<std::uint32_t, std::uint32_t> kOracleInvalid[] = {{449, 25}, {0, 3}, {0, 18}, {1, 3}};
constexpr std::size_t kOracleInvalidCount = 226;

class C3dRealFile : public ::testing::TestWithParam<RealFile> {};

TEST_P(C3dRealFile, HeaderParametersAndLabels) {
  const RealFile& rf = GetParam();
  auto file = read_c3d_file(kData / rf.name);
  ASSERT_TRUE(file) << file.error().to_string();
  EXPECT_EQ(file->processor, rf.processor);
  EXPECT_EQ(file->real_storage, rf.real);
  EXPECT_NEAR(file->scale, 1.0f / 12.0f, 1e-6f);
  EXPECT_EQ(file->first_frame, 1u);
  EXPECT_EQ(file->last_frame, 450u);
  EXPECT_EQ(file->analog_per_frame, 64u);  // ANALOG:USED 16 at 200 Hz over 50 Hz.
  EXPECT_EQ(file->units, "mm");
  const MarkerSet& m = file->markers;
  EXPECT_EQ(m.frame_count, 450u);
  EXPECT_DOUBLE_EQ(m.rate, 50.0);
  ASSERT_EQ(m.marker_count(), 26u);
  for (std::size_t i = 0; i < 26; ++i) EXPECT_EQ(m.labels[i], kLabels[i]) << i;
  ASSERT_EQ(m.positions.size(), 450u * 26u);
  ASSERT_EQ(m.valid.size(), 450u * 26u);
  ASSERT_EQ(file->residuals.size(), 450u * 26u);
}

TEST_P(C3dRealFile, MatchesPythonC3dReader) {
  auto file = read_c3d_file(kData / GetParam().name);
  ASSERT_TRUE(file) << file.error().to_string();
  const MarkerSet& m = file->markers;
  const float tol = test::kC3dOracleMm;
  for (const OracleSample& s : kOracle) {
    const std::size_t i = std::size_t{s.frame} * 26 + s.marker;
    ASSERT_TRUE(m.valid[i]) << s.frame << "," << s.marker;
    EXPECT_NEAR(m.positions[i].x, s.x, tol) << s.frame << "," << s.marker;
    EXPECT_NEAR(m.positions[i].y, s.y, tol) << s.frame << "," << s.marker;
    EXPECT_NEAR(m.positions[i].z, s.z, tol) << s.frame << "," << s.marker;
    EXPECT_NEAR(file->residuals[i], s.residual, tol) << s.frame << "," << s.marker;
  }
  for (auto [f, k] : kOracleInvalid) {
    const std::size_t i = std::size_t{f} * 26 + k;
    EXPECT_EQ(m.valid[i], 0) << f << "," << k;
    EXPECT_EQ(m.positions[i], glm::vec3(0.0f));
  }
  EXPECT_EQ(static_cast<std::size_t>(std::count(m.valid.begin(), m.valid.end(), 0)), kOracleInvalidCount);
}

INSTANTIATE_TEST_SUITE_P(Eb015, C3dRealFile, ::testing::ValuesIn(kRealFiles), [](const auto& test_info) {
  return std::string(test_info.param.name).substr(0, 7);
});

TEST(C3dRealFiles, SamePositionsInAllFourFormats) {
  auto base = read_c3d_file(kData / "Eb015pi.c3d");
  ASSERT_TRUE(base) << base.error().to_string();
  const float tol = test::kC3dIntScaleSlack * base->scale;
  for (const char* name : {"Eb015pr.c3d", "Eb015vr.c3d", "Eb015sr.c3d"}) {
    auto other = read_c3d_file(kData / name);
    ASSERT_TRUE(other) << other.error().to_string();
    ASSERT_EQ(other->markers.positions.size(), base->markers.positions.size());
    float worst = 0.0f;
    for (std::size_t i = 0; i < base->markers.positions.size(); ++i) {
      ASSERT_EQ(other->markers.valid[i], base->markers.valid[i]) << name << " sample " << i;
      const glm::vec3 d = glm::abs(other->markers.positions[i] - base->markers.positions[i]);
      worst = std::max({worst, d.x, d.y, d.z, std::abs(other->residuals[i] - base->residuals[i])});
    }
    EXPECT_LE(worst, tol) << name;
  }
}

// ---------------------------------------------------------------------------------------------------
// Real files that other readers read and this one once refused.

struct OddFile {
  const char* name;
  C3dProcessor processor;
  bool real;
  float scale;  // |POINT:SCALE|
  std::uint32_t frames, points;
  double rate;
  std::uint32_t analog_per_frame;  // ANALOG:USED times samples per channel per frame
  const char* first_label;
  const char* last_label;  // of the POINT:USED labels
  std::size_t invalid;     // samples with a negative residual
  OracleSample samples[3];
};

// Values from the independent Python reader `c3d` 0.5.2 (PyPI, with numpy 1.26.4):
//   r = c3d.Reader(open(NAME, "rb")); fr = np.stack([p[:, :4] for _, p, _ in r.read_frames()])
//   fr.shape, r.header.first_frame, r.header.last_frame, r.point_rate, r.point_scale,
//   r.analog_used * r.analog_per_frame, r.point_labels, (fr[:, :, 3] < 0).sum(), fr[f, m]
// (fr[f, m]: x, y, z in mm, residual; printed as float32). golfswing.c3d: 8 analog channels at one
// sample per frame. The SGI pair holds the same trial as sample02/pc_int.c3d, which gives the same
// values.
const OddFile kOddFiles[] = {
    {"golfswing.c3d",
     C3dProcessor::intel,
     true,
     1.0f,
     514,
     29,
     107.52688,
     8,
     "Channel103",
     "Channel831",
     0,
     {{0, 0, 1376.014404296875f, 554.7598876953125f, 527.0156860351562f, 1.0f},
      {171, 5, 628.4893798828125f, 563.4822387695312f, 366.9710388183594f, 1.0f},
      {513, 2, 1338.4412841796875f, 326.56219482421875f, 412.3280029296875f, 1.0f}}},
    {"sgi_int.c3d",
     C3dProcessor::mips,
     false,
     0.28118187f,
     89,
     36,
     50.0,
     64,
     "RFT1",
     "LFA3",
     228,
     {{29, 5, 374.8154296875f, 747.3814086914062f, 217.07240295410156f, 1.124727487564087f},
      {44, 35, -59.610557556152344f, 1048.5272216796875f, 975.7011108398438f, 1.4059092998504639f},
      {88, 2, 404.33953857421875f, 2171.286376953125f, 73.66964721679688f, 0.28118187189102173f}}},
    {"sgi_real.c3d",
     C3dProcessor::mips,
     true,
     0.28118187f,
     89,
     36,
     50.0,
     64,
     "RFT1",
     "LFA3",
     228,
     {{29, 5, 374.8154296875f, 747.3814086914062f, 217.07240295410156f, 1.124727487564087f},
      {44, 35, -59.610557556152344f, 1048.5272216796875f, 975.7011108398438f, 1.4059092998504639f},
      {88, 2, 404.33953857421875f, 2171.286376953125f, 73.66964721679688f, 0.28118187189102173f}}},
};

// gtest prints a failing parameter by this, not as bytes.
void PrintTo(const OddFile& f, std::ostream* os) {
  *os << f.name;
}

class C3dOddFile : public ::testing::TestWithParam<OddFile> {};

TEST_P(C3dOddFile, ReadsAsPythonC3dDoes) {
  const OddFile& of = GetParam();
  auto file = read_c3d_file(kData / of.name);
  ASSERT_TRUE(file) << file.error().to_string();
  EXPECT_EQ(file->processor, of.processor);
  EXPECT_EQ(file->real_storage, of.real);
  EXPECT_FLOAT_EQ(file->scale, of.scale);
  EXPECT_EQ(file->first_frame, 1u);
  EXPECT_EQ(file->last_frame, of.frames);
  EXPECT_EQ(file->analog_per_frame, of.analog_per_frame);
  EXPECT_EQ(file->units, "mm");
  const MarkerSet& m = file->markers;
  EXPECT_EQ(m.frame_count, of.frames);
  EXPECT_NEAR(m.rate, of.rate, 1e-4);
  ASSERT_EQ(m.marker_count(), of.points);
  EXPECT_EQ(m.labels.front(), of.first_label);
  EXPECT_EQ(m.labels.back(), of.last_label);
  ASSERT_EQ(m.positions.size(), std::size_t{of.frames} * of.points);
  const float tol = test::kC3dOracleMm;
  for (const OracleSample& s : of.samples) {
    const std::size_t i = std::size_t{s.frame} * of.points + s.marker;
    ASSERT_TRUE(m.valid[i]) << s.frame << "," << s.marker;
    EXPECT_NEAR(m.positions[i].x, s.x, tol) << s.frame << "," << s.marker;
    EXPECT_NEAR(m.positions[i].y, s.y, tol) << s.frame << "," << s.marker;
    EXPECT_NEAR(m.positions[i].z, s.z, tol) << s.frame << "," << s.marker;
    EXPECT_NEAR(file->residuals[i], s.residual, tol) << s.frame << "," << s.marker;
  }
  EXPECT_EQ(static_cast<std::size_t>(std::count(m.valid.begin(), m.valid.end(), 0)), of.invalid);
}

INSTANTIATE_TEST_SUITE_P(Issue14, C3dOddFile, ::testing::ValuesIn(kOddFiles), [](const auto& test_info) {
  std::string n = test_info.param.name;
  return n.substr(0, n.find('.'));
});

TEST(C3dOddFiles, SgiIntAndRealAgree) {
  auto i = read_c3d_file(kData / "sgi_int.c3d");
  auto r = read_c3d_file(kData / "sgi_real.c3d");
  ASSERT_TRUE(i) << i.error().to_string();
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(i->markers.labels, r->markers.labels);
  EXPECT_EQ(i->markers.valid, r->markers.valid);
  ASSERT_EQ(i->markers.positions.size(), r->markers.positions.size());
  for (std::size_t k = 0; k < i->markers.positions.size(); ++k) {
    const glm::vec3 d = glm::abs(i->markers.positions[k] - r->markers.positions[k]);
    ASSERT_LE(std::max({d.x, d.y, d.z}), test::kC3dIntScaleSlack * i->scale) << k;
  }
}

// Compares every frame with the Python reader when the test venv exists (tests/python/c3d_compare.py).
TEST(C3dRealFiles, AllFramesMatchPythonC3dWhenAvailable) {
  const std::filesystem::path python = test_python();
  const std::filesystem::path script =
      std::filesystem::path(SIGNCOM_SOURCE_DIR) / "tests/python/c3d_compare.py";
  if (!std::filesystem::exists(python)) GTEST_SKIP() << "no test Python venv at " << python;
  std::vector<std::string> names;
  for (const RealFile& rf : kRealFiles) names.emplace_back(rf.name);
  for (const OddFile& of : kOddFiles) names.emplace_back(of.name);
  for (const std::string& name : names) {
    auto file = read_c3d_file(kData / name);
    ASSERT_TRUE(file) << file.error().to_string();
    const std::filesystem::path dump =
        std::filesystem::temp_directory_path() / ("signcom_c3d_" + name + ".txt");
    {
      std::ofstream out(dump);
      out.precision(9);
      const MarkerSet& m = file->markers;
      out << m.frame_count << ' ' << m.marker_count() << '\n';
      for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i];
        out << int{m.valid[i]} << ' ' << p.x << ' ' << p.y << ' ' << p.z << ' ' << file->residuals[i] << '\n';
      }
    }
    // -W ignore: c3d warns about the sample13 file's POINT:DATA_START and missing parameters.
    const std::string command = python.string() + " -W ignore " + script.string() + " " +
                                (kData / name).string() + " " + dump.string();
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    std::filesystem::remove(dump);
  }
}

// ---------------------------------------------------------------------------------------------------
// Small files built here: one header block, parameter blocks 2-3, data from block 4.

struct Sample {
  float x, y, z, word;  // word: the 4th (residual/camera) value, as an integer for INT storage
};

struct Builder {
  C3dProcessor processor = C3dProcessor::intel;
  std::uint8_t key = 0x50;
  std::uint8_t param_block = 2;
  std::uint8_t param_blocks = 2;    // the parameter header's byte 2
  std::uint8_t processor_byte = 0;  // 0: from `processor`
  float scale = 0.5f;               // negative: REAL storage
  float rate = 100.0f;
  std::vector<std::string> labels = {"A", "B"};
  std::vector<std::string> labels2;
  std::uint16_t analog_used = 0;
  float analog_rate = 0.0f;
  std::uint16_t header_data_start = 4;                // word 9
  std::optional<std::uint16_t> param_data_start = 4;  // POINT:DATA_START, none when empty
  std::optional<std::int16_t> last_link;              // overrides the last record's offset to next
  std::size_t last_link_at = 0;                       // where build() wrote that offset
  std::vector<std::vector<Sample>> frames = {
      {{1, 2, 3, 0x0102}, {-4, 5, -6, 3}},
      {{7, 8, 9, 1}, {10, -11, 12, -1}},
  };

  std::vector<std::byte> out;

  void put8(std::size_t at, std::uint8_t v) {
    if (out.size() < at + 1) out.resize(at + 1);
    out[at] = static_cast<std::byte>(v);
  }
  void put16(std::size_t at, std::uint16_t v) {
    if (processor == C3dProcessor::mips) {
      put8(at, static_cast<std::uint8_t>(v >> 8));
      put8(at + 1, static_cast<std::uint8_t>(v));
    } else {
      put8(at, static_cast<std::uint8_t>(v));
      put8(at + 1, static_cast<std::uint8_t>(v >> 8));
    }
  }
  void putf(std::size_t at, float v) {
    if (processor == C3dProcessor::dec) {
      // VAX F: the IEEE bits of 4 v with the 16-bit halves swapped (exact for normal values).
      const auto bits = std::bit_cast<std::uint32_t>(v * 4.0f);
      put16(at, static_cast<std::uint16_t>(bits >> 16));
      put16(at + 2, static_cast<std::uint16_t>(bits));
      return;
    }
    const auto bits = std::bit_cast<std::uint32_t>(v);
    if (processor == C3dProcessor::mips) {
      put16(at, static_cast<std::uint16_t>(bits >> 16));
      put16(at + 2, static_cast<std::uint16_t>(bits));
    } else {
      put16(at, static_cast<std::uint16_t>(bits));
      put16(at + 2, static_cast<std::uint16_t>(bits >> 16));
    }
  }

  // Appends a record at `at`; returns the offset after it.
  std::size_t group(std::size_t at, std::int8_t id, const std::string& name) {
    put8(at, static_cast<std::uint8_t>(name.size()));
    put8(at + 1, static_cast<std::uint8_t>(-id));
    for (std::size_t i = 0; i < name.size(); ++i) put8(at + 2 + i, static_cast<std::uint8_t>(name[i]));
    const std::size_t link = at + 2 + name.size();
    put16(link, 3);
    put8(link + 2, 0);
    return link + 3;
  }
  // `data` writes the elements at the offset it gets and returns their size in bytes.
  template <class Data>
  std::size_t param(std::size_t at, std::int8_t id, const std::string& name, std::int8_t type,
                    std::vector<std::uint8_t> dims, Data data) {
    put8(at, static_cast<std::uint8_t>(name.size()));
    put8(at + 1, static_cast<std::uint8_t>(id));
    for (std::size_t i = 0; i < name.size(); ++i) put8(at + 2 + i, static_cast<std::uint8_t>(name[i]));
    const std::size_t link = at + 2 + name.size();
    put8(link + 2, static_cast<std::uint8_t>(type));
    put8(link + 3, static_cast<std::uint8_t>(dims.size()));
    for (std::size_t i = 0; i < dims.size(); ++i) put8(link + 4 + i, dims[i]);
    const std::size_t data_at = link + 4 + dims.size();
    const std::size_t size = data(data_at);
    put8(data_at + size, 0);  // Description length.
    put16(link, static_cast<std::uint16_t>(data_at + size + 1 - link));
    last_link_at = link;
    return data_at + size + 1;
  }
  std::size_t strings(std::size_t at, std::int8_t id, const std::string& name,
                      const std::vector<std::string>& s, std::uint8_t width) {
    return param(at, id, name, -1, {width, static_cast<std::uint8_t>(s.size())}, [&](std::size_t d) {
      for (std::size_t k = 0; k < s.size(); ++k) {
        for (std::size_t c = 0; c < width; ++c) {
          put8(d + k * width + c, static_cast<std::uint8_t>(c < s[k].size() ? s[k][c] : ' '));
        }
      }
      return s.size() * width;
    });
  }

  std::vector<std::byte> build() {
    out.assign(512 * 3, std::byte{0});
    const auto points = static_cast<std::uint16_t>(frames.empty() ? 0 : frames[0].size());
    const std::uint32_t ratio = analog_used > 0 ? static_cast<std::uint32_t>(analog_rate / rate) : 0;
    const std::uint32_t analog = analog_used * ratio;
    put8(0, param_block);
    put8(1, key);
    put16(2, points);
    put16(4, static_cast<std::uint16_t>(analog));
    put16(6, 1);
    put16(8, static_cast<std::uint16_t>(frames.size()));
    put16(10, 0);
    putf(12, scale);
    put16(16, header_data_start);
    put16(18, static_cast<std::uint16_t>(ratio));
    putf(20, rate);
    const std::size_t p0 = 512;
    put8(p0, 1);
    put8(p0 + 1, 0x50);
    put8(p0 + 2, param_blocks);
    const std::uint8_t type_byte = processor == C3dProcessor::intel ? 84
                                   : processor == C3dProcessor::dec ? 85
                                                                    : 86;
    put8(p0 + 3, processor_byte != 0 ? processor_byte : type_byte);
    std::size_t at = group(p0 + 4, 1, "POINT");
    at = param(at, 1, "USED", 2, {}, [&](std::size_t d) { return put16(d, points), std::size_t{2}; });
    at = param(at, 1, "SCALE", 4, {}, [&](std::size_t d) { return putf(d, scale), std::size_t{4}; });
    at = param(at, 1, "RATE", 4, {}, [&](std::size_t d) { return putf(d, rate), std::size_t{4}; });
    if (param_data_start) {
      at = param(at, 1, "DATA_START", 2, {},
                 [&](std::size_t d) { return put16(d, *param_data_start), std::size_t{2}; });
    }
    at = strings(at, 1, "LABELS", labels, 4);
    if (!labels2.empty()) at = strings(at, 1, "LABELS2", labels2, 4);
    at = strings(at, 1, "UNITS", {"mm"}, 4);
    at = group(at, 2, "ANALOG");
    at = param(at, 2, "USED", 2, {}, [&](std::size_t d) { return put16(d, analog_used), std::size_t{2}; });
    at = param(at, 2, "RATE", 4, {}, [&](std::size_t d) { return putf(d, analog_rate), std::size_t{4}; });
    put8(at, 0);  // End of the section.
    if (last_link) put16(last_link_at, static_cast<std::uint16_t>(*last_link));
    const bool real = scale < 0.0f;
    const std::size_t word = real ? 4 : 2;
    std::size_t d = 3 * 512;
    for (const auto& frame : frames) {
      for (const Sample& s : frame) {
        for (float v : {s.x / (real ? 1.0f : scale), s.y / (real ? 1.0f : scale), s.z / (real ? 1.0f : scale),
                        s.word}) {
          if (real) {
            putf(d, v);
          } else {
            put16(d, static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(v))));
          }
          d += word;
        }
      }
      for (std::uint32_t a = 0; a < analog; ++a, d += word) {
        if (real) {
          putf(d, 1234.0f);
        } else {
          put16(d, 0x7777);
        }
      }
    }
    return out;
  }
};

Result<C3dFile> read(const std::vector<std::byte>& bytes) {
  return read_c3d(bytes, "t.c3d");
}

void expect_small_file(const C3dFile& f, float residual_scale) {
  const MarkerSet& m = f.markers;
  ASSERT_EQ(m.frame_count, 2u);
  ASSERT_EQ(m.marker_count(), 2u);
  EXPECT_EQ(m.labels[0], "A");
  EXPECT_EQ(m.labels[1], "B");
  EXPECT_DOUBLE_EQ(m.rate, 100.0);
  EXPECT_EQ(f.units, "mm");
  EXPECT_EQ(m.positions[0], glm::vec3(1, 2, 3));
  EXPECT_EQ(m.positions[1], glm::vec3(-4, 5, -6));
  EXPECT_EQ(m.positions[2], glm::vec3(7, 8, 9));
  EXPECT_EQ(m.valid, (std::vector<std::uint8_t>{1, 1, 1, 0}));
  EXPECT_EQ(m.positions[3], glm::vec3(0.0f));              // Invalid: residual word -1.
  EXPECT_FLOAT_EQ(f.residuals[0], 2.0f * residual_scale);  // Low byte 0x02 of 0x0102.
  EXPECT_FLOAT_EQ(f.residuals[1], 3.0f * residual_scale);
  EXPECT_FLOAT_EQ(f.residuals[2], 1.0f * residual_scale);
  EXPECT_LT(f.residuals[3], 0.0f);
}

TEST(C3dBuilt, IntAndRealInEveryProcessorFormat) {
  for (C3dProcessor p : {C3dProcessor::intel, C3dProcessor::dec, C3dProcessor::mips}) {
    for (float scale : {0.5f, -0.5f}) {
      SCOPED_TRACE(std::string(to_string(p)) + (scale < 0 ? " REAL" : " INT"));
      Builder b;
      b.processor = p;
      b.scale = scale;
      auto f = read(b.build());
      ASSERT_TRUE(f) << f.error().to_string();
      EXPECT_EQ(f->processor, p);
      EXPECT_EQ(f->real_storage, scale < 0);
      EXPECT_FLOAT_EQ(f->scale, 0.5f);
      expect_small_file(*f, 0.5f);
    }
  }
}

TEST(C3dBuilt, SkipsAnalogSamplesBetweenFrames) {
  for (float scale : {0.5f, -0.5f}) {
    Builder b;
    b.scale = scale;
    b.analog_used = 3;
    b.analog_rate = 400.0f;  // 4 samples per channel per frame: 12 words after each frame's points.
    auto f = read(b.build());
    ASSERT_TRUE(f) << f.error().to_string();
    EXPECT_EQ(f->analog_per_frame, 12u);
    expect_small_file(*f, 0.5f);
  }
}

TEST(C3dBuilt, AnalogRateNotAMultipleOfPointRateIsUnsupported) {
  Builder b;
  b.analog_used = 1;
  b.analog_rate = 150.0f;
  auto f = read(b.build());
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::unsupported);
}

TEST(C3dBuilt, Labels2ContinuesLabels) {
  Builder b;
  b.labels = {"A"};
  b.labels2 = {"B   ", "C"};  // Trailing blanks are trimmed; the third label is cut by POINT:USED 2.
  auto f = read(b.build());
  ASSERT_TRUE(f) << f.error().to_string();
  EXPECT_EQ(f->markers.labels, (std::vector<std::string>{"A", "B"}));
}

TEST(C3dBuilt, MissingLabelsAreNamedByIndex) {
  Builder b;
  b.labels = {"A"};
  auto f = read(b.build());
  ASSERT_TRUE(f) << f.error().to_string();
  EXPECT_EQ(f->markers.labels, (std::vector<std::string>{"A", "POINT2"}));
}

TEST(C3dBuilt, BadKeyByte) {
  Builder b;
  b.key = 0x51;
  auto f = read(b.build());
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::bad_magic);
  EXPECT_EQ(f.error().where, "t.c3d@byte 1");
}

TEST(C3dBuilt, ParameterPointerPastTheEnd) {
  Builder b;
  b.param_block = 200;
  auto f = read(b.build());
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::out_of_bounds);
  EXPECT_EQ(f.error().where, "t.c3d@byte 0");
  b.param_block = 0;
  f = read(b.build());
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::bad_value);
}

// c3d.org sample13 (PhoeniX) stores POINT:DATA_START 0 and the block in the header; a file could
// as well do the reverse. Either one that is not 0 gives the data start.
TEST(C3dBuilt, DataStartFromWhicheverOfHeaderAndParameterIsNotZero) {
  for (const auto& [header, param] : std::vector<std::pair<std::uint16_t, std::optional<std::uint16_t>>>{
           {4, 0}, {0, 4}, {4, std::nullopt}, {4, 4}}) {
    SCOPED_TRACE(testing::Message() << "header " << header << " parameter " << param.value_or(9999));
    Builder b;
    b.header_data_start = header;
    b.param_data_start = param;
    auto f = read(b.build());
    ASSERT_TRUE(f) << f.error().to_string();
    expect_small_file(*f, 0.5f);
  }
}

TEST(C3dBuilt, DataStartZeroInHeaderAndParameter) {
  using Start = std::optional<std::uint16_t>;
  for (const Start param : {Start{0}, Start{}}) {
    Builder b;
    b.header_data_start = 0;
    b.param_data_start = param;
    auto f = read(b.build());
    ASSERT_FALSE(f);
    EXPECT_EQ(f.error().code, ErrorCode::bad_value);
    EXPECT_EQ(f.error().where, "t.c3d@byte 16");
    EXPECT_NE(f.error().message.find("POINT:DATA_START"), std::string::npos) << f.error().message;
  }
}

// The last record's offset to next leaves the parameter section: -1 as in c3d.org sample18, 1, or a
// step past the section's end, as the Intel-order offset of the SGI files of c3d.org sample02 is.
// Here the header gives the section one block (bytes 512-1023) and everything after the last record
// up to the data (byte 1536) is garbage, with no end marker: the record is the last one and the
// garbage is not read. With a two-block section the step to byte 1100 is followed, onto the garbage.
TEST(C3dBuilt, LastRecordOffsetOutsideTheSection) {
  for (C3dProcessor p : {C3dProcessor::mips, C3dProcessor::intel}) {
    for (const int target : {-1, 1, 1100}) {
      for (const std::uint8_t blocks : {std::uint8_t{1}, std::uint8_t{2}}) {
        SCOPED_TRACE(testing::Message() << to_string(p) << " link " << target << " blocks " << int{blocks});
        Builder b;
        b.processor = p;
        b.param_blocks = blocks;
        b.build();
        ASSERT_LT(b.last_link_at + 9, 1024u);  // The section fits one block.
        const int link = target == 1100 ? 1100 - static_cast<int>(b.last_link_at) : target;
        b.last_link = static_cast<std::int16_t>(link);
        auto bytes = b.build();
        for (std::size_t i = b.last_link_at + 9; i < 1536; ++i) bytes[i] = std::byte{0x41};
        auto f = read(bytes);
        if (target == 1100 && blocks == 2) {
          ASSERT_FALSE(f);
          EXPECT_TRUE(printable_ascii(f.error().to_string())) << f.error().to_string();
          continue;
        }
        ASSERT_TRUE(f) << f.error().to_string();
        expect_small_file(*f, 0.5f);
      }
    }
  }
}

// A name of non-printable bytes, a backslash and a quote is quoted escaped: the message holds
// printable ASCII only.
TEST(C3dBuilt, ErrorMessagesEscapeFileBytes) {
  Builder b;
  auto bytes = b.build();
  // The first parameter, POINT:USED, after the 10-byte POINT group record at 516: name at 528-531,
  // type at 534.
  ASSERT_EQ(std::to_integer<char>(bytes[528]), 'U');
  bytes[528] = std::byte{0x01};
  bytes[529] = std::byte{0xff};
  bytes[530] = std::byte{'\\'};
  bytes[531] = std::byte{'\''};
  bytes[534] = std::byte{7};
  auto f = read(bytes);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::bad_value);
  EXPECT_EQ(f.error().where, "t.c3d@byte 534");
  EXPECT_NE(f.error().message.find(R"(parameter '\x01\xff\\\'' has type 7)"), std::string::npos)
      << f.error().message;
  EXPECT_TRUE(printable_ascii(f.error().to_string())) << f.error().to_string();
}

TEST(C3dBuilt, UnknownProcessorType) {
  Builder b;
  b.processor_byte = 83;
  auto f = read(b.build());
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::bad_value);
  EXPECT_EQ(f.error().where, "t.c3d@byte 515");
}

TEST(C3dBuilt, TruncatedDataNamesTheFrame) {
  Builder b;
  auto bytes = b.build();
  bytes.pop_back();  // The last byte of frame 2 (16 bytes per INT frame, data from byte 1536).
  auto f = read(bytes);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::truncated);
  EXPECT_EQ(f.error().where, "t.c3d@byte 1552");
  EXPECT_NE(f.error().message.find("frame 2 of 2"), std::string::npos) << f.error().message;
  bytes.resize(100);
  f = read(bytes);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::truncated);
  EXPECT_EQ(f.error().where, "t.c3d@byte 0");
}

TEST(C3dBuilt, InvalidResidualInRealStorage) {
  Builder b;
  b.scale = -0.5f;
  b.frames[0][0].word = -0.5f;  // Any negative 4th float is invalid.
  auto f = read(b.build());
  ASSERT_TRUE(f) << f.error().to_string();
  EXPECT_EQ(f->markers.valid[0], 0);
  EXPECT_EQ(f->markers.positions[0], glm::vec3(0.0f));
}

TEST(C3dBuilt, DecReservedOperandAndDirtyZero) {
  Builder b;
  b.processor = C3dProcessor::dec;
  b.scale = -0.5f;
  auto bytes = b.build();
  // Sample (frame 0, marker 0) x at byte 1536: exponent 0, sign 0, non-zero fraction reads as 0.
  bytes[1536] = std::byte{0x12};
  bytes[1537] = std::byte{0x00};
  bytes[1538] = std::byte{0x34};
  bytes[1539] = std::byte{0x56};
  // Sample (frame 0, marker 1) y at byte 1556: sign 1, exponent 0 is the reserved operand (invalid).
  bytes[1556] = std::byte{0x00};
  bytes[1557] = std::byte{0x80};
  auto f = read(bytes);
  ASSERT_TRUE(f) << f.error().to_string();
  EXPECT_EQ(f->markers.valid[0], 1);
  EXPECT_EQ(f->markers.positions[0], glm::vec3(0, 2, 3));
  EXPECT_EQ(f->markers.valid[1], 0);
}

// ---------------------------------------------------------------------------------------------------
// Robustness: nothing crashes on truncated or mutated input.

TEST(C3dRobustness, EveryTruncationOfASmallFile) {
  Builder b;
  b.analog_used = 1;
  b.analog_rate = 200.0f;
  const auto bytes = b.build();
  ASSERT_TRUE(read(bytes));
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto f = read_c3d(std::span(bytes).first(n), "t.c3d");
    EXPECT_FALSE(f) << "length " << n;
  }
}

TEST(C3dRobustness, RandomMutationsOfRealFiles) {
  std::mt19937 rng(12345);
  for (const char* name : {"Eb015pi.c3d", "Eb015vr.c3d", "Eb015sr.c3d", "sgi_int.c3d"}) {
    const auto original = read_all(kData / name);
    ASSERT_TRUE(read_c3d(original, name));
    auto bytes = original;
    for (int round = 0; round < 1000; ++round) {
      bytes = original;
      const int edits = 1 + static_cast<int>(rng() % 8);
      for (int e = 0; e < edits; ++e) {
        // Most edits hit the header and parameter blocks, where the structure lives.
        const std::size_t span = rng() % 4 == 0 ? bytes.size() : 512 * 10;
        bytes[rng() % span] = static_cast<std::byte>(rng());
      }
      if (rng() % 8 == 0) bytes.resize(rng() % bytes.size());
      auto f = read_c3d(bytes, name);
      if (f) {
        const std::size_t n = std::size_t{f->markers.frame_count} * f->markers.marker_count();
        EXPECT_EQ(f->markers.positions.size(), n);
        EXPECT_EQ(f->markers.valid.size(), n);
        EXPECT_EQ(f->residuals.size(), n);
      } else {
        EXPECT_NE(f.error().where.find("@byte "), std::string::npos) << f.error().to_string();
        EXPECT_TRUE(printable_ascii(f.error().to_string())) << f.error().to_string();
      }
    }
  }
}

TEST(C3dFileIo, MissingFileIsAnIoError) {
  auto f = read_c3d_file(kData / "no-such-file.c3d");
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::io);
}

}  // namespace
}  // namespace signcom::import
