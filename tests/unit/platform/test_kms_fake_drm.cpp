// KmsAgainstFakeDrm: the KMS backend's modesetting and page-flip code (KmsOutput, unmodified,
// through libdrm) run against the fake DRM device of fake_drm.cpp (LD_PRELOAD). This checks our use
// of the kernel's KMS uAPI (which ioctls, with which flags and in which order; TEST_ONLY before
// commits, one flip in flight, the legacy fallback), NOT a display: no pixel reaches a screen.

#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <drm_fourcc.h>
#include <gtest/gtest.h>

#include "fake_drm.h"
#include "kms_output.h"
#include "signcom/platform/display.h"

namespace signcom::platform::detail {
namespace {

class KmsAgainstFakeDrm : public ::testing::Test {
 protected:
  void SetUp() override {
    auto stats = reinterpret_cast<FakeDrmStatsFn>(dlsym(RTLD_DEFAULT, "fake_drm_stats"));
    auto config = reinterpret_cast<FakeDrmConfigFn>(dlsym(RTLD_DEFAULT, "fake_drm_config"));
    if (stats == nullptr || config == nullptr) GTEST_SKIP() << "the fake DRM device is not preloaded (run through ctest)";
    stats_ = stats();
    config_ = config();
    *stats_ = FakeDrmStats{};
    *config_ = FakeDrmConfig{};
  }
  void TearDown() override {
    if (fd_ >= 0) close(fd_);
  }
  int open_device() {
    fd_ = open(kFakeDrmPath, O_RDWR | O_CLOEXEC);
    return fd_;
  }

  FakeDrmStats* stats_ = nullptr;
  FakeDrmConfig* config_ = nullptr;
  int fd_ = -1;
};

TEST_F(KmsAgainstFakeDrm, AtomicModesetTestsFirstThenFlipsWithMonotonicEvents) {
  ASSERT_GE(open_device(), 0);
  auto out = KmsOutput::open(fd_);
  ASSERT_TRUE(out) << out.error().to_string();
  EXPECT_TRUE(out->atomic());
  EXPECT_EQ(out->mode().width, 640);  // the preferred mode, not the first listed
  EXPECT_EQ(out->mode().height, 480);
  EXPECT_EQ(out->crtc_id(), 41u);
  EXPECT_EQ(out->plane_id(), 31u);
  auto fb1 = out->add_framebuffer(1, 640, 480, 640 * 4, DRM_FORMAT_XRGB8888);
  auto fb2 = out->add_framebuffer(2, 640, 480, 640 * 4, DRM_FORMAT_XRGB8888);
  ASSERT_TRUE(fb1 && fb2);
  ASSERT_TRUE(out->modeset(*fb1));
  EXPECT_EQ(stats_->atomic_test_only, 1u);
  EXPECT_EQ(stats_->modesets, 1u);
  EXPECT_EQ(stats_->legacy_setcrtc, 0u);
  std::int64_t last = 0;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(out->queue_flip(i % 2 == 0 ? *fb2 : *fb1));
    EXPECT_TRUE(out->flip_pending());
    auto t = out->wait_for_flip();
    ASSERT_TRUE(t) << t.error().to_string();
    EXPECT_FALSE(out->flip_pending());
    if (i > 0) {
      EXPECT_GE(*t - last, 16666000);  // one 60 Hz period (events carry microseconds), CLOCK_MONOTONIC
    }
    last = *t;
  }
  EXPECT_EQ(stats_->flip_events, 10u);
  EXPECT_EQ(out->stats().flips_completed, 10u);
  EXPECT_EQ(stats_->atomic_test_only, 11u);  // every commit tested first
  EXPECT_EQ(stats_->busy, 0u);
  EXPECT_EQ(stats_->errors, 0u);
  EXPECT_EQ(stats_->unknown_ioctls, 0u);
}

TEST_F(KmsAgainstFakeDrm, AtMostOneFlipInFlight) {
  ASSERT_GE(open_device(), 0);
  auto out = KmsOutput::open(fd_);
  ASSERT_TRUE(out);
  auto fb1 = out->add_framebuffer(1, 640, 480, 2560, DRM_FORMAT_XRGB8888);
  auto fb2 = out->add_framebuffer(2, 640, 480, 2560, DRM_FORMAT_XRGB8888);
  ASSERT_TRUE(fb1 && fb2 && out->modeset(*fb1));
  ASSERT_TRUE(out->queue_flip(*fb2));
  ASSERT_TRUE(out->queue_flip(*fb1));  // waits for the first flip's event before queuing
  EXPECT_EQ(out->stats().waits_for_previous_flip, 1u);
  EXPECT_EQ(stats_->busy, 0u);  // the device never saw a second flip while one was in flight
  ASSERT_TRUE(out->wait_for_flip());
  EXPECT_EQ(stats_->flip_events, 2u);
}

TEST_F(KmsAgainstFakeDrm, LegacySetCrtcAndPageFlipWithoutAtomic) {
  config_->no_atomic = true;
  ASSERT_GE(open_device(), 0);
  auto out = KmsOutput::open(fd_);
  ASSERT_TRUE(out) << out.error().to_string();
  EXPECT_FALSE(out->atomic());
  auto fb1 = out->add_framebuffer(7, 640, 480, 2560, DRM_FORMAT_XRGB8888);
  ASSERT_TRUE(fb1 && out->modeset(*fb1));
  EXPECT_EQ(stats_->legacy_setcrtc, 1u);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(out->queue_flip(*fb1));
    ASSERT_TRUE(out->wait_for_flip());
  }
  EXPECT_EQ(stats_->legacy_page_flips, 3u);
  EXPECT_EQ(stats_->atomic_commits, 0u);
  EXPECT_EQ(stats_->flip_events, 3u);
}

TEST_F(KmsAgainstFakeDrm, FallsBackToLegacyWhenTestOnlyIsRefused) {
  config_->refuse_test_only = true;
  ASSERT_GE(open_device(), 0);
  auto out = KmsOutput::open(fd_);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->atomic());
  auto fb1 = out->add_framebuffer(1, 640, 480, 2560, DRM_FORMAT_XRGB8888);
  ASSERT_TRUE(fb1 && out->modeset(*fb1));
  EXPECT_FALSE(out->atomic());
  EXPECT_EQ(stats_->atomic_commits, 0u);  // nothing committed that the test refused
  EXPECT_EQ(stats_->legacy_setcrtc, 1u);
  ASSERT_TRUE(out->queue_flip(*fb1));
  ASSERT_TRUE(out->wait_for_flip());
  EXPECT_EQ(stats_->legacy_page_flips, 1u);
}

TEST_F(KmsAgainstFakeDrm, BadFramebufferIsAnErrorNamingTheIoctl) {
  ASSERT_GE(open_device(), 0);
  auto out = KmsOutput::open(fd_);
  ASSERT_TRUE(out);
  auto fb = out->add_framebuffer(0, 640, 480, 2560, DRM_FORMAT_XRGB8888);  // GEM handle 0
  ASSERT_FALSE(fb);
  EXPECT_EQ(fb.error().code, ErrorCode::io);
  EXPECT_NE(fb.error().message.find("ADDFB2"), std::string::npos);
}

TEST_F(KmsAgainstFakeDrm, WaitWithoutAFlipInFlightReturnsAtOnce) {
  ASSERT_GE(open_device(), 0);
  auto out = KmsOutput::open(fd_);
  ASSERT_TRUE(out);
  auto t = out->wait_for_flip(10);
  EXPECT_TRUE(t);
}

}  // namespace
}  // namespace signcom::platform::detail

namespace signcom::platform {
namespace {

// The whole backend over the fake: KMS setup succeeds, then GBM (which needs a real DRM driver or
// dumb buffers that the fake does not model) refuses; the result is an error, never a crash.
TEST(KmsAgainstFakeDrmBackend, OpenFailsCleanlyWhereGbmCannotRun) {
  if (dlsym(RTLD_DEFAULT, "fake_drm_stats") == nullptr) GTEST_SKIP() << "the fake DRM device is not preloaded";
  DisplayOptions o;
  o.drm_device = "/dev/dri/card0";
  auto d = open_display(DisplayKind::kms, o);
  if (d) {
    GTEST_SKIP() << "GBM ran over the fake device (software GBM): nothing to check here";
  }
  EXPECT_TRUE(d.error().code == ErrorCode::unsupported || d.error().code == ErrorCode::io) << d.error().to_string();
}

}  // namespace
}  // namespace signcom::platform
