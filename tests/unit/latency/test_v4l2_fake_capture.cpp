// V4l2AgainstFakeCapture: the V4L2 camera backend against the LD_PRELOAD fake capture device
// (tests/fakes/fake_v4l2.cpp). These tests check our use of the V4L2 uAPI (format negotiation, mmap
// buffers, DQBUF timestamps and their clock flags, YUYV and MJPEG), not a driver. The marker
// detector then runs on the frames as they come out of the backend.

#include <dlfcn.h>

#include <linux/videodev2.h>

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "fake_v4l2.h"
#include "signcom/latency/marker_detector.h"
#include "signcom/platform/camera.h"
#include "signcom/platform/clock.h"
#include "tolerances.h"

namespace signcom::platform {
namespace {

template <class Fn>
Fn fake(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, name));
}

// A ramp: luma = (x + 2y) mod 256, so every pixel's position is checkable.
void ramp(std::uint32_t, std::uint8_t* luma, std::uint32_t w, std::uint32_t h) {
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) luma[y * w + x] = static_cast<std::uint8_t>((x + 2 * y) & 0xff);
  }
}

// Flat grey whose level is the frame's sequence number times 10 (mod 250).
void flat_by_sequence(std::uint32_t seq, std::uint8_t* luma, std::uint32_t w, std::uint32_t h) {
  std::memset(luma, static_cast<int>((seq * 10) % 250), std::size_t{w} * h);
}

class V4l2AgainstFakeCapture : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = fake<FakeV4l2ConfigFn>("fake_v4l2_config");
    stats_ = fake<FakeV4l2StatsFn>("fake_v4l2_stats");
    if (config_ == nullptr) GTEST_SKIP() << "the fake V4L2 device is not preloaded (run through ctest)";
    *config_() = FakeV4l2Config{};
  }

  CameraConfig camera(PixelFormat format, std::uint32_t w = 320, std::uint32_t h = 240) const {
    CameraConfig c;
    c.device = kFakeV4l2Path;
    c.width = w;
    c.height = h;
    c.format = format;
    return c;
  }

  FakeV4l2ConfigFn config_ = nullptr;
  FakeV4l2StatsFn stats_ = nullptr;
};

TEST_F(V4l2AgainstFakeCapture, NegotiatesYuyvAndMapsBuffers) {
  const auto before = *stats_();
  auto cam = open_v4l2_camera(camera(PixelFormat::yuyv, 300, 250));
  ASSERT_TRUE(cam) << cam.error().to_string();
  const CameraFormat f = (*cam)->format();
  EXPECT_EQ(f.format, PixelFormat::yuyv);
  EXPECT_EQ(f.width, 320u);  // the driver's nearest size
  EXPECT_EQ(f.height, 240u);
  EXPECT_EQ(f.bytes_per_line, 640u);
  EXPECT_EQ(f.buffers, 4u);
  EXPECT_EQ(f.frame_period_ns, 33'333'333);
  EXPECT_EQ(stats_()->last_pixelformat, V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(stats_()->maps, before.maps + 4);
  EXPECT_EQ(stats_()->queued, before.queued + 4);
  EXPECT_EQ(stats_()->streamon, before.streamon + 1);
  EXPECT_EQ(stats_()->unknown_ioctls, before.unknown_ioctls);
  cam->reset();
  EXPECT_EQ(stats_()->streamoff, before.streamoff + 1);
  EXPECT_EQ(stats_()->unmaps, before.unmaps + 4);
  EXPECT_EQ(stats_()->buffers, 0u);  // REQBUFS(0) freed them
}

TEST_F(V4l2AgainstFakeCapture, YuyvLumaIsExact) {
  config_()->paint = ramp;
  auto cam = open_v4l2_camera(camera(PixelFormat::yuyv));
  ASSERT_TRUE(cam) << cam.error().to_string();
  auto frame = (*cam)->capture(100);
  ASSERT_TRUE(frame) << frame.error().to_string();
  ASSERT_TRUE(frame->has_value());
  const LumaFrame& fr = **frame;
  ASSERT_EQ(fr.luma.size(), 320u * 240u);
  EXPECT_FALSE(fr.corrupt);
  for (std::uint32_t y = 0; y < 240; y += 7) {
    for (std::uint32_t x = 0; x < 320; x += 5) {
      ASSERT_EQ(fr.luma[y * 320 + x], static_cast<std::uint8_t>((x + 2 * y) & 0xff)) << x << "," << y;
    }
  }
}

TEST_F(V4l2AgainstFakeCapture, MjpegIsDecodedToLuma) {
  config_()->paint = flat_by_sequence;
  auto cam = open_v4l2_camera(camera(PixelFormat::mjpeg, 160, 120));
  ASSERT_TRUE(cam) << cam.error().to_string();
  EXPECT_EQ((*cam)->format().format, PixelFormat::mjpeg);
  EXPECT_EQ(stats_()->last_pixelformat, V4L2_PIX_FMT_MJPEG);
  for (int i = 0; i < 6; ++i) {  // more frames than buffers: each is requeued
    auto frame = (*cam)->capture(100);
    ASSERT_TRUE(frame) << frame.error().to_string();
    ASSERT_TRUE(frame->has_value());
    const LumaFrame& fr = **frame;
    EXPECT_FALSE(fr.corrupt);
    EXPECT_EQ(fr.sequence, static_cast<std::uint32_t>(i));
    const int expected = (i * 10) % 250;
    for (const std::uint8_t v : fr.luma) {
      ASSERT_NEAR(static_cast<int>(v), expected, signcom::test::kJpegFlatLuma) << "frame " << i;
    }
  }
}

TEST_F(V4l2AgainstFakeCapture, FallsBackToTheOfferedFormat) {
  config_()->offer_yuyv = false;
  auto cam = open_v4l2_camera(camera(PixelFormat::yuyv));
  ASSERT_TRUE(cam) << cam.error().to_string();
  EXPECT_EQ((*cam)->format().format, PixelFormat::mjpeg);
}

TEST_F(V4l2AgainstFakeCapture, NeitherFormatIsUnsupported) {
  config_()->offer_yuyv = false;
  config_()->offer_mjpeg = false;
  auto cam = open_v4l2_camera(camera(PixelFormat::yuyv));
  ASSERT_FALSE(cam);
  EXPECT_EQ(cam.error().code, ErrorCode::unsupported);
}

TEST_F(V4l2AgainstFakeCapture, MissingDeviceIsAnIoError) {
  CameraConfig c = camera(PixelFormat::yuyv);
  c.device = "/nonexistent/video9";
  auto cam = open_v4l2_camera(c);
  ASSERT_FALSE(cam);
  EXPECT_EQ(cam.error().code, ErrorCode::io);
}

TEST_F(V4l2AgainstFakeCapture, MonotonicBufferStampsAreUsed) {
  const std::int64_t t0 = monotonic_ns();
  auto cam = open_v4l2_camera(camera(PixelFormat::yuyv));
  ASSERT_TRUE(cam) << cam.error().to_string();
  const std::int64_t t1 = monotonic_ns();
  std::int64_t first = 0;
  for (int i = 0; i < 5; ++i) {
    auto frame = (*cam)->capture(100);
    ASSERT_TRUE(frame && frame->has_value());
    const LumaFrame& fr = **frame;
    EXPECT_EQ(fr.clock, FrameClock::monotonic);
    EXPECT_FALSE(fr.start_of_exposure);
    if (i == 0) {
      first = fr.timestamp_ns;
      // STREAMON happened inside open; the fake stamps frame 0 at STREAMON (microsecond timeval).
      EXPECT_GE(first, t0 - 1000);
      EXPECT_LE(first, t1);
    } else {
      // Frame k at k / 30 s after frame 0, to the timeval's microsecond.
      EXPECT_NEAR(static_cast<double>(fr.timestamp_ns - first), i * 1e9 / 30.0, 1000.0);
    }
  }
}

TEST_F(V4l2AgainstFakeCapture, CopyClockFallsBackToDequeueTime) {
  config_()->timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_COPY;
  auto cam = open_v4l2_camera(camera(PixelFormat::yuyv));
  ASSERT_TRUE(cam) << cam.error().to_string();
  const std::int64_t t0 = monotonic_ns();
  auto frame = (*cam)->capture(100);
  const std::int64_t t1 = monotonic_ns();
  ASSERT_TRUE(frame && frame->has_value());
  EXPECT_EQ((*frame)->clock, FrameClock::dequeue);
  EXPECT_GE((*frame)->timestamp_ns, t0);
  EXPECT_LE((*frame)->timestamp_ns, t1);
}

TEST_F(V4l2AgainstFakeCapture, StartOfExposureFlagIsReported) {
  config_()->timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  auto cam = open_v4l2_camera(camera(PixelFormat::yuyv));
  ASSERT_TRUE(cam) << cam.error().to_string();
  auto frame = (*cam)->capture(100);
  ASSERT_TRUE(frame && frame->has_value());
  EXPECT_EQ((*frame)->clock, FrameClock::monotonic);
  EXPECT_TRUE((*frame)->start_of_exposure);
}

TEST_F(V4l2AgainstFakeCapture, SequenceGapsCountDroppedFrames) {
  config_()->skip_every = 3;  // sequence numbers 0 1 2 _ 4 5 _ ...
  auto cam = open_v4l2_camera(camera(PixelFormat::yuyv));
  ASSERT_TRUE(cam) << cam.error().to_string();
  std::uint32_t dropped = 0;
  for (int i = 0; i < 6; ++i) {
    auto frame = (*cam)->capture(100);
    ASSERT_TRUE(frame && frame->has_value());
    dropped += (*frame)->dropped;
  }
  EXPECT_EQ(dropped, 2u);
}

TEST_F(V4l2AgainstFakeCapture, RequestedRateIsSetWithSParm) {
  CameraConfig c = camera(PixelFormat::yuyv);
  c.fps = 60;
  auto cam = open_v4l2_camera(c);
  ASSERT_TRUE(cam) << cam.error().to_string();
  EXPECT_EQ((*cam)->format().frame_period_ns, 16'666'666);
}

TEST_F(V4l2AgainstFakeCapture, DetectorFindsTheDefaultPatternsFlashes) {
  // The fake's default pattern lights a 16x16 patch at (8, 8) on frames 5..9, 15..19: the detector
  // reports a rise at frame 5, a fall at 10, a rise at 15, each bounded by one 30 Hz period.
  for (const PixelFormat format : {PixelFormat::yuyv, PixelFormat::mjpeg}) {
    auto cam = open_v4l2_camera(camera(format));
    ASSERT_TRUE(cam) << cam.error().to_string();
    latency::MarkerDetectorConfig dc;
    dc.patch = {10, 10, 12, 12};
    latency::MarkerDetector detector(dc, (*cam)->format().frame_period_ns);
    std::vector<std::pair<std::uint32_t, latency::MarkerDetection>> found;
    for (int i = 0; i < 20; ++i) {
      auto frame = (*cam)->capture(100);
      ASSERT_TRUE(frame && frame->has_value());
      if (auto d = detector.feed(**frame)) found.emplace_back((*frame)->sequence, *d);
    }
    ASSERT_EQ(found.size(), 3u) << to_string(format);
    EXPECT_EQ(found[0].first, 5u);
    EXPECT_EQ(found[0].second.edge, latency::Edge::rise);
    EXPECT_EQ(found[1].first, 10u);
    EXPECT_EQ(found[1].second.edge, latency::Edge::fall);
    EXPECT_EQ(found[2].first, 15u);
    EXPECT_EQ(found[0].second.error_ns, 33'333'333);
  }
}

}  // namespace
}  // namespace signcom::platform
