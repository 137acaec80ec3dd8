// KmsAgainstFakeDrm: the KMS backend's modesetting and page-flip code (KmsOutput, unmodified,
// through libdrm) run against the fake DRM device of fake_drm.cpp (LD_PRELOAD). This checks our use
// of the kernel's KMS uAPI (which ioctls, with which flags and in which order; TEST_ONLY before
// commits, one flip in flight, the legacy fallback, which frame a present stamp belongs to), NOT a
// display: no pixel reaches a screen, and the vblanks are the fake's simulated schedule.

#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

#include <drm_fourcc.h>
#include <gtest/gtest.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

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
    auto flips = reinterpret_cast<FakeDrmFlipLogFn>(dlsym(RTLD_DEFAULT, "fake_drm_flip_log"));
    if (stats == nullptr || config == nullptr || flips == nullptr) {
      GTEST_SKIP() << "the fake DRM device is not preloaded (run through ctest)";
    }
    stats_ = stats();
    config_ = config();
    flips_ = flips();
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

  // The device's record of the completed flip that put `fb` on screen (null: none did).
  const FakeDrmFlip* flip_of(std::uint32_t fb) const {
    for (std::uint64_t i = 0; i < flips_->count && i < FakeDrmFlipLog::kCapacity; ++i)
      if (flips_->flips[i].fb == fb) return &flips_->flips[i];
    return nullptr;
  }

  FakeDrmStats* stats_ = nullptr;
  FakeDrmConfig* config_ = nullptr;
  const FakeDrmFlipLog* flips_ = nullptr;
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

// On a vblank schedule a flip stays in flight until the next vblank, so that a second flip queued
// without waiting would be refused with EBUSY.
TEST_F(KmsAgainstFakeDrm, AtMostOneFlipInFlight) {
  config_->vblank_period_ns = 8'000'000;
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

// The fake itself: on a schedule it refuses a flip while one is queued (as the kernel does), and
// its events carry the vblank's count and time and the flip's user data.
TEST_F(KmsAgainstFakeDrm, ScheduledFlipsCompleteAtVblanksWithTheirSequenceAndUserData) {
  config_->no_atomic = true;
  config_->vblank_period_ns = 5'000'000;
  ASSERT_GE(open_device(), 0);
  auto out = KmsOutput::open(fd_);
  ASSERT_TRUE(out);
  auto fb1 = out->add_framebuffer(1, 640, 480, 2560, DRM_FORMAT_XRGB8888);
  auto fb2 = out->add_framebuffer(2, 640, 480, 2560, DRM_FORMAT_XRGB8888);
  ASSERT_TRUE(fb1 && fb2 && out->modeset(*fb1));
  struct Seen {
    unsigned sequence = 0;
    std::int64_t ns = 0;
  } seen;
  ASSERT_EQ(drmModePageFlip(fd_, out->crtc_id(), *fb2, DRM_MODE_PAGE_FLIP_EVENT, &seen), 0);
  EXPECT_NE(drmModePageFlip(fd_, out->crtc_id(), *fb1, DRM_MODE_PAGE_FLIP_EVENT, &seen), 0);
  EXPECT_EQ(errno, EBUSY);
  EXPECT_EQ(stats_->busy, 1u);
  drmEventContext ctx{};
  ctx.version = 2;
  ctx.page_flip_handler = [](int, unsigned sequence, unsigned sec, unsigned usec, void* data) {
    auto* s = static_cast<Seen*>(data);
    s->sequence = sequence;
    s->ns = std::int64_t{sec} * 1'000'000'000 + std::int64_t{usec} * 1000;
  };
  ASSERT_EQ(drmHandleEvent(fd_, &ctx), 0);  // blocks in read() until the vblank thread writes it
  ASSERT_EQ(flips_->count, 1u);
  const FakeDrmFlip& f = flips_->flips[0];
  EXPECT_EQ(f.fb, *fb2);
  EXPECT_EQ(f.user_data, reinterpret_cast<std::uintptr_t>(&seen));
  EXPECT_EQ(seen.sequence, f.sequence);
  EXPECT_EQ(seen.ns, f.completed_ns);
  EXPECT_GE(f.sequence, 1u);
  EXPECT_GT(f.completed_ns, f.queued_ns);
  EXPECT_LE(f.completed_ns - f.queued_ns, 5'000'000);  // the next vblank, not a later one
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

// KmsOutput::present, as the KMS display calls it, on a vblank schedule: each frame is shown from
// its own framebuffer, so that the device's flip log says which frame every flip put on screen.
// Every FrameTiming must name the frame whose flip its present_ns is: the stamp and the vblank
// sequence equal those of the logged flip of framebuffer[stamped_index()], and of no other.
class KmsPresentStamps : public KmsAgainstFakeDrm, public ::testing::WithParamInterface<FlipWait> {};

TEST_P(KmsPresentStamps, EachStampIsTheFlipOfTheFrameItNames) {
  const FlipWait wait = GetParam();
  constexpr std::int64_t kPeriodNs = 4'000'000;
  constexpr std::uint32_t kFrames = 24;
  config_->vblank_period_ns = kPeriodNs;
  ASSERT_GE(open_device(), 0);
  auto out = KmsOutput::open(fd_);
  ASSERT_TRUE(out) << out.error().to_string();
  std::vector<std::uint32_t> fbs;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    auto fb = out->add_framebuffer(100 + i, 640, 480, 2560, DRM_FORMAT_XRGB8888);
    ASSERT_TRUE(fb);
    fbs.push_back(*fb);
  }
  std::int64_t last_ns = 0;
  std::uint32_t last_sequence = 0;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    auto p = out->present(fbs[i], wait);
    ASSERT_TRUE(p) << p.error().to_string();
    const FrameTiming& t = p->timing;
    ASSERT_EQ(t.index, i);
    EXPECT_EQ(t.source, StampSource::page_flip);
    const int behind = wait == FlipWait::own || i == 0 ? 0 : 1;
    EXPECT_EQ(t.frames_behind, behind) << "frame " << i;
    EXPECT_EQ(t.stamped_index(), i - static_cast<std::uint32_t>(t.frames_behind));
    EXPECT_EQ(out->flip_pending(), wait == FlipWait::previous && i > 0) << "frame " << i;
    const std::uint32_t stamped = static_cast<std::uint32_t>(t.stamped_index());
    if (stamped == 0) {  // the modeset: no flip, no event
      EXPECT_EQ(p->sequence, 0u);
      EXPECT_EQ(flip_of(fbs[0]), nullptr);
    } else {
      const FakeDrmFlip* f = flip_of(fbs[stamped]);
      ASSERT_NE(f, nullptr) << "frame " << i << " names frame " << stamped
                            << ", whose flip has not completed";
      EXPECT_EQ(t.present_ns, f->completed_ns) << "frame " << i << ": the stamp is not the flip of frame "
                                               << stamped << " (sequence " << f->sequence << ")";
      EXPECT_EQ(p->sequence, f->sequence) << "frame " << i << " names frame " << stamped;
      EXPECT_EQ(f->user_data, reinterpret_cast<std::uintptr_t>(&*out));
      if (stamped >= 2) {
        EXPECT_GT(p->sequence, last_sequence);  // one flip per vblank at most, in frame order
        EXPECT_GE(t.present_ns - last_ns, kPeriodNs - 1000);
      }
      last_ns = t.present_ns;
      last_sequence = p->sequence;
    }
    // The framebuffer that left the screen is the one shown before the stamped frame's.
    const std::uint32_t retired = stamped >= 1 ? fbs[stamped - 1] : 0;
    EXPECT_EQ(p->retired_fb, retired) << "frame " << i;
  }
  ASSERT_TRUE(out->wait_for_flip());
  EXPECT_EQ(flips_->count, kFrames - 1);  // every frame after the modeset flipped once
  for (std::uint32_t k = 0; k + 1 < kFrames && k < flips_->count; ++k) {
    EXPECT_EQ(flips_->flips[k].fb, fbs[k + 1]);
  }
  EXPECT_EQ(stats_->busy, 0u);
  EXPECT_EQ(stats_->errors, 0u);
}

INSTANTIATE_TEST_SUITE_P(FlipWaits, KmsPresentStamps, ::testing::Values(FlipWait::own, FlipWait::previous),
                         [](const ::testing::TestParamInfo<FlipWait>& p) {
                           return p.param == FlipWait::own ? std::string("Own") : std::string("Previous");
                         });

}  // namespace
}  // namespace signcom::platform::detail

namespace signcom::platform {
namespace {

// The whole backend over the fake: KMS setup succeeds, then GBM (which needs a real DRM driver or
// dumb buffers that the fake does not model) refuses; the result is an error, never a crash.
TEST(KmsAgainstFakeDrmBackend, OpenFailsCleanlyWhereGbmCannotRun) {
  if (dlsym(RTLD_DEFAULT, "fake_drm_stats") == nullptr)
    GTEST_SKIP() << "the fake DRM device is not preloaded";
  DisplayOptions o;
  o.drm_device = "/dev/dri/card0";
  auto d = open_display(DisplayKind::kms, o);
  if (d) {
    GTEST_SKIP() << "GBM ran over the fake device (software GBM): nothing to check here";
  }
  EXPECT_TRUE(d.error().code == ErrorCode::unsupported || d.error().code == ErrorCode::io)
      << d.error().to_string();
}

}  // namespace
}  // namespace signcom::platform
