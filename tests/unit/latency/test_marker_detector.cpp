// The camera marker detector on synthetic frames and on a YUV4MPEG2 file.

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "signcom/latency/marker_detector.h"
#include "signcom/platform/camera.h"

namespace signcom::latency {
namespace {

constexpr std::int64_t kPeriod = 40'000'000;  // 25 Hz

// Paints 32x24 frames: background 30, patch (4, 4, 8x8) at `level(t)`.
platform::SyntheticCameraConfig patch_camera(std::function<std::uint8_t(std::int64_t)> level,
                                             std::uint32_t frames) {
  platform::SyntheticCameraConfig c;
  c.width = 32;
  c.height = 24;
  c.start_ns = 1'000'000'000;
  c.period_ns = kPeriod;
  c.frames = frames;
  c.paint = [level](std::int64_t t, std::span<std::uint8_t> luma) {
    std::fill(luma.begin(), luma.end(), std::uint8_t{30});
    for (std::uint32_t y = 4; y < 12; ++y) {
      for (std::uint32_t x = 4; x < 12; ++x) luma[y * 32 + x] = level(t);
    }
  };
  return c;
}

MarkerDetectorConfig patch_config() {
  MarkerDetectorConfig c;
  c.patch = {4, 4, 8, 8};
  c.threshold = 128;
  c.hysteresis = 10;
  return c;
}

TEST(MarkerDetector, FindsTheFirstLitFrameWithinOnePeriod) {
  // The marker lights at t = 1.1 s and goes dark at 1.3 s: frames are at 1.0 + k * 0.04 s, so the
  // first lit frame is k = 3 (1.12 s) and the first dark one k = 8 (1.32 s).
  const std::int64_t on = 1'100'000'000, off = 1'300'000'000;
  auto cam = platform::make_synthetic_camera(patch_camera(
      [&](std::int64_t t) { return std::uint8_t{t >= on && t < off ? std::uint8_t{240} : std::uint8_t{20}}; },
      12));
  MarkerDetector det(patch_config(), cam->format().frame_period_ns);
  std::vector<MarkerDetection> found;
  while (true) {
    auto f = cam->capture(0);
    ASSERT_TRUE(f);
    if (!f->has_value()) break;
    if (auto d = det.feed(**f)) found.push_back(*d);
  }
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].edge, Edge::rise);
  EXPECT_EQ(found[0].t_ns, 1'120'000'000);
  EXPECT_EQ(found[0].error_ns, kPeriod);
  EXPECT_DOUBLE_EQ(found[0].mean, 240.0);
  // The bound holds: the true time lies in (t - period, t].
  EXPECT_GT(on, found[0].t_ns - found[0].error_ns);
  EXPECT_LE(on, found[0].t_ns);
  EXPECT_EQ(found[1].edge, Edge::fall);
  EXPECT_EQ(found[1].t_ns, 1'320'000'000);
  const ProbeEvent e = MarkerDetector::to_event(found[0]);
  EXPECT_EQ(e.kind, EventKind::camera);
  EXPECT_EQ(e.error_ns, kPeriod);
}

TEST(MarkerDetector, HysteresisIgnoresFlickerNearTheThreshold) {
  MarkerDetector det(patch_config(), kPeriod);
  std::vector<std::uint8_t> luma(32 * 24, 30);
  platform::LumaFrame f;
  f.width = 32;
  f.height = 24;
  f.luma = luma;
  auto set = [&](std::uint8_t v) {
    for (std::uint32_t y = 4; y < 12; ++y) {
      for (std::uint32_t x = 4; x < 12; ++x) luma[y * 32 + x] = v;
    }
  };
  int detections = 0;
  for (const int v : {20, 130, 120, 136, 137, 139, 200, 125, 119, 117, 100}) {
    set(static_cast<std::uint8_t>(v));
    f.timestamp_ns += kPeriod;
    if (det.feed(f)) ++detections;
  }
  // Lit only above 138 (139), dark again only below 118 (117).
  EXPECT_EQ(detections, 2);
}

TEST(MarkerDetector, CorruptFramesAndOutOfFramePatchesAreIgnored) {
  MarkerDetectorConfig c = patch_config();
  c.patch = {30, 20, 8, 8};  // past the 32x24 frame's edge
  MarkerDetector outside(c, kPeriod);
  std::vector<std::uint8_t> luma(32 * 24, 255);
  platform::LumaFrame f;
  f.width = 32;
  f.height = 24;
  f.luma = luma;
  EXPECT_FALSE(outside.feed(f));
  f.luma = std::span<const std::uint8_t>(luma).first(10);  // shorter than width x height
  MarkerDetector inside(patch_config(), kPeriod);
  EXPECT_FALSE(inside.feed(f));
  f.luma = luma;
  f.corrupt = true;
  EXPECT_FALSE(inside.feed(f));
}

TEST(MarkerDetector, UnknownPeriodIsMeasuredAndWidenedByDrops) {
  MarkerDetector det(patch_config(), 0);
  std::vector<std::uint8_t> dark(32 * 24, 0), lit(32 * 24, 255);
  platform::LumaFrame f;
  f.width = 32;
  f.height = 24;
  f.luma = dark;
  f.timestamp_ns = 0;
  EXPECT_FALSE(det.feed(f));
  f.timestamp_ns = 50'000'000;
  EXPECT_FALSE(det.feed(f));
  f.luma = lit;
  f.timestamp_ns = 100'000'000;
  f.dropped = 1;
  auto d = det.feed(f);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->error_ns, 100'000'000);  // the 50 ms period, plus one more for the dropped frame
}

TEST(MarkerDetector, Y4mFramesDriveTheDetector) {
  // A 16x8 C420jpeg file at 30 fps: frames 0-1 dark, 2-3 lit in the patch (0, 0, 4x4).
  const std::string path = (std::filesystem::temp_directory_path() / "signcom_marker.y4m").string();
  {
    std::ofstream out(path, std::ios::binary);
    out << "YUV4MPEG2 W16 H8 F30:1 Ip A1:1 C420jpeg XYSCSS=420JPEG\n";
    for (int k = 0; k < 4; ++k) {
      out << "FRAME\n";
      std::string y(16 * 8, static_cast<char>(16));
      if (k >= 2) {
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) y[static_cast<std::size_t>(r * 16 + c)] = static_cast<char>(235);
        }
      }
      out << y << std::string(2 * 8 * 4, static_cast<char>(128));
    }
  }
  auto cam = platform::open_y4m_camera(path, 5'000);
  ASSERT_TRUE(cam) << cam.error().to_string();
  EXPECT_EQ((*cam)->format().frame_period_ns, 33'333'333);
  MarkerDetectorConfig c;
  c.patch = {0, 0, 4, 4};
  MarkerDetector det(c, (*cam)->format().frame_period_ns);
  std::vector<MarkerDetection> found;
  for (int k = 0; k < 5; ++k) {
    auto f = (*cam)->capture(0);
    ASSERT_TRUE(f) << f.error().to_string();
    if (!f->has_value()) {
      EXPECT_EQ(k, 4);
      break;
    }
    EXPECT_EQ((*f)->clock, platform::FrameClock::synthetic);
    if (auto d = det.feed(**f)) found.push_back(*d);
  }
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].t_ns, 5'000 + 2 * 33'333'333);
  std::filesystem::remove(path);
}

TEST(MarkerDetector, BadY4mHeadersAreErrors) {
  const std::string path = (std::filesystem::temp_directory_path() / "signcom_bad.y4m").string();
  auto write = [&](const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
  };
  write("MPEG4 W16 H8\n");
  EXPECT_EQ(platform::open_y4m_camera(path, 0).error().code, ErrorCode::bad_magic);
  write("YUV4MPEG2 W16 H8\n");
  EXPECT_EQ(platform::open_y4m_camera(path, 0).error().code, ErrorCode::syntax);  // no frame rate
  write("YUV4MPEG2 W16 H8 F30:0\n");
  EXPECT_EQ(platform::open_y4m_camera(path, 0).error().code, ErrorCode::syntax);
  write("YUV4MPEG2 W0 H8 F30:1\n");
  EXPECT_EQ(platform::open_y4m_camera(path, 0).error().code, ErrorCode::bad_value);
  write("YUV4MPEG2 W16 H8 F30:1 C411\n");
  EXPECT_EQ(platform::open_y4m_camera(path, 0).error().code, ErrorCode::unsupported);
  write("YUV4MPEG2 W16 H8 F30:1 Cmono\nFRAME\nshort");
  auto cam = platform::open_y4m_camera(path, 0);
  ASSERT_TRUE(cam);
  EXPECT_EQ((*cam)->capture(0).error().code, ErrorCode::truncated);
  write("YUV4MPEG2 W16 H8 F30:1 Cmono\nFRAMX\n");
  cam = platform::open_y4m_camera(path, 0);
  ASSERT_TRUE(cam);
  EXPECT_EQ((*cam)->capture(0).error().code, ErrorCode::syntax);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace signcom::latency
