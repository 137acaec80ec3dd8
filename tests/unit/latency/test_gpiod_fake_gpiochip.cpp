// GpiodAgainstFakeGpiochip: the libgpiod 1.6 backend (unmodified libgpiod) against the LD_PRELOAD
// fake gpiochip (tests/fakes/fake_gpiochip.cpp). These tests check our use of the GPIO character
// device uAPI v1 (requests, values, both-edge events with timestamps, draining the 16-event FIFO,
// overflow), not a kernel.

#include <dlfcn.h>
#include <gpiod.h>

#include <array>

#include <gtest/gtest.h>

#include "fake_gpiochip.h"
#include "signcom/platform/clock.h"
#include "signcom/platform/gpio.h"

namespace signcom::platform {
namespace {

template <class Fn>
Fn fake(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, name));
}

class GpiodAgainstFakeGpiochip : public ::testing::Test {
 protected:
  void SetUp() override {
    stats_ = fake<FakeGpiochipStatsFn>("fake_gpiochip_stats");
    config_ = fake<FakeGpiochipConfigFn>("fake_gpiochip_config");
    drive_ = fake<FakeGpiochipDriveFn>("fake_gpiochip_drive");
    pending_ = fake<FakeGpiochipPendingFn>("fake_gpiochip_pending");
    if (stats_ == nullptr) GTEST_SKIP() << "the fake gpiochip is not preloaded (run through ctest)";
    *config_() = FakeGpiochipConfig{};
  }

  GpioConfig wired() const {
    GpioConfig c;
    c.chip = "gpiochip0";
    c.marker_line = static_cast<int>(kFakeWireOut);
    c.photodiode_line = static_cast<int>(kFakeWireIn);
    return c;
  }

  FakeGpiochipStatsFn stats_ = nullptr;
  FakeGpiochipConfigFn config_ = nullptr;
  FakeGpiochipDriveFn drive_ = nullptr;
  FakeGpiochipPendingFn pending_ = nullptr;
};

TEST_F(GpiodAgainstFakeGpiochip, BackendIsGpiod) {
  EXPECT_EQ(gpio_backend_name(), "gpiod");
}

TEST_F(GpiodAgainstFakeGpiochip, RequestsLinesWithConsumerAndDirection) {
  const auto before = *stats_();
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  EXPECT_EQ(stats_()->handle_requests, before.handle_requests + 1);
  EXPECT_EQ(stats_()->event_requests, before.event_requests + 1);
  EXPECT_EQ(stats_()->unknown_ioctls, before.unknown_ioctls);
  // The lines' info as another process (gpioinfo) would see it, through libgpiod directly.
  gpiod_chip* chip = gpiod_chip_open_lookup("gpiochip0");
  ASSERT_NE(chip, nullptr);
  EXPECT_STREQ(gpiod_chip_label(chip), kFakeGpiochipLabel);
  EXPECT_EQ(gpiod_chip_num_lines(chip), kFakeGpiochipLines);
  gpiod_line* out = gpiod_chip_get_line(chip, kFakeWireOut);
  gpiod_line* in = gpiod_chip_get_line(chip, kFakeWireIn);
  ASSERT_NE(out, nullptr);
  ASSERT_NE(in, nullptr);
  EXPECT_TRUE(gpiod_line_is_used(out));
  EXPECT_STREQ(gpiod_line_consumer(out), "signcom-player");
  EXPECT_EQ(gpiod_line_direction(out), GPIOD_LINE_DIRECTION_OUTPUT);
  EXPECT_EQ(gpiod_line_direction(in), GPIOD_LINE_DIRECTION_INPUT);
  EXPECT_STREQ(gpiod_line_name(in), "GPIO27");
  // A second request of a held line is refused (EBUSY), and open_gpio reports it.
  EXPECT_NE(gpiod_line_request_output(out, "other", 0), 0);
  gpiod_chip_close(chip);
  auto second = open_gpio(wired());
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().code, ErrorCode::io);
  gpio->reset();
  // Released on close: the lines can be had again.
  auto third = open_gpio(wired());
  EXPECT_TRUE(third) << third.error().to_string();
}

TEST_F(GpiodAgainstFakeGpiochip, MissingLineAndChipAreErrors) {
  GpioConfig c = wired();
  c.photodiode_line = 99;
  auto gpio = open_gpio(c);
  ASSERT_FALSE(gpio);
  EXPECT_EQ(gpio.error().code, ErrorCode::not_found);
  c = wired();
  c.chip = "gpiochip9";
  gpio = open_gpio(c);
  ASSERT_FALSE(gpio);
  EXPECT_EQ(gpio.error().code, ErrorCode::io);
}

TEST_F(GpiodAgainstFakeGpiochip, MarkerValueReachesTheWiredInput) {
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  auto v = (*gpio)->photodiode_value();
  ASSERT_TRUE(v);
  EXPECT_FALSE(*v);
  ASSERT_TRUE((*gpio)->set_marker(true));
  v = (*gpio)->photodiode_value();
  ASSERT_TRUE(v);
  EXPECT_TRUE(*v);
  ASSERT_TRUE((*gpio)->set_marker(false));
  EXPECT_FALSE(*(*gpio)->photodiode_value());
  EXPECT_EQ((*gpio)->stats().marker_pulses, 1u);
}

TEST_F(GpiodAgainstFakeGpiochip, BothEdgesWithMonotonicTimestampsInOrder) {
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  const std::int64_t t0 = monotonic_ns();
  ASSERT_TRUE((*gpio)->set_marker(true));
  ASSERT_TRUE((*gpio)->set_marker(false));
  const std::int64_t t1 = monotonic_ns();
  std::array<GpioEdgeEvent, 8> events{};
  auto n = (*gpio)->read_events(events, 100);
  ASSERT_TRUE(n) << n.error().to_string();
  ASSERT_EQ(*n, 2u);
  EXPECT_EQ(events[0].edge, GpioEdge::rising);
  EXPECT_EQ(events[1].edge, GpioEdge::falling);
  EXPECT_GE(events[0].timestamp_ns, t0);
  EXPECT_LE(events[0].timestamp_ns, events[1].timestamp_ns);
  EXPECT_LE(events[1].timestamp_ns, t1);
  // Nothing left: a zero-timeout read returns at once with none.
  n = (*gpio)->read_events(events, 0);
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 0u);
}

TEST_F(GpiodAgainstFakeGpiochip, InjectedStampsArePassedThroughExactly) {
  config_()->wire_out = -1;  // the photodiode alone drives the input
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  const std::uint64_t base = static_cast<std::uint64_t>(monotonic_ns());
  ASSERT_EQ(drive_(kFakeWireIn, 1, base + 1000), 0);
  ASSERT_EQ(drive_(kFakeWireIn, 0, base + 5'001'234), 0);
  std::array<GpioEdgeEvent, 4> events{};
  auto n = (*gpio)->read_events(events, 0);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, 2u);
  EXPECT_EQ(events[0].timestamp_ns, static_cast<std::int64_t>(base + 1000));
  EXPECT_EQ(events[1].timestamp_ns, static_cast<std::int64_t>(base + 5'001'234));
  EXPECT_EQ((*gpio)->stats().realtime_stamps, 0u);
}

TEST_F(GpiodAgainstFakeGpiochip, ActiveLowPhotodiodeSwapsEdges) {
  config_()->wire_out = -1;
  GpioConfig c = wired();
  c.photodiode_active_low = true;
  auto gpio = open_gpio(c);
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  // Lit pulls the physical line low: a physical falling edge is a logical rising one.
  ASSERT_EQ(drive_(kFakeWireIn, 1, 0), 0);  // dark (idle high): logical falling
  ASSERT_EQ(drive_(kFakeWireIn, 0, 0), 0);  // lit
  std::array<GpioEdgeEvent, 4> events{};
  auto n = (*gpio)->read_events(events, 0);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, 2u);
  EXPECT_EQ(events[0].edge, GpioEdge::falling);
  EXPECT_EQ(events[1].edge, GpioEdge::rising);
  EXPECT_TRUE(*(*gpio)->photodiode_value());
}

TEST_F(GpiodAgainstFakeGpiochip, DrainsMoreThanOneReadFull) {
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  // 16 edges: exactly the kernel FIFO. Drained fully in one call, the read finding it full counted.
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE((*gpio)->set_marker(true));
    ASSERT_TRUE((*gpio)->set_marker(false));
  }
  EXPECT_EQ(pending_(kFakeWireIn), 16);
  std::array<GpioEdgeEvent, 64> events{};
  auto n = (*gpio)->read_events(events, 0);
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 16u);
  EXPECT_EQ(pending_(kFakeWireIn), 0);
  for (std::size_t i = 0; i < *n; ++i) {
    EXPECT_EQ(events[i].edge, i % 2 == 0 ? GpioEdge::rising : GpioEdge::falling) << i;
    if (i > 0) {
      EXPECT_GE(events[i].timestamp_ns, events[i - 1].timestamp_ns);
    }
  }
  EXPECT_EQ((*gpio)->stats().full_reads, 1u);
  EXPECT_EQ((*gpio)->stats().repeated_edges, 0u);
}

TEST_F(GpiodAgainstFakeGpiochip, SmallOutputSpanLeavesTheRestQueued) {
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE((*gpio)->set_marker(true));
    ASSERT_TRUE((*gpio)->set_marker(false));
  }
  std::array<GpioEdgeEvent, 3> three{};
  auto n = (*gpio)->read_events(three, 0);
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 3u);
  EXPECT_EQ(pending_(kFakeWireIn), 7);
  std::array<GpioEdgeEvent, 16> rest{};
  n = (*gpio)->read_events(rest, 0);
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 7u);
  EXPECT_EQ(rest[0].edge, GpioEdge::falling);  // the 4th edge of rise, fall, rise, fall, ...
}

TEST_F(GpiodAgainstFakeGpiochip, BurstBeyondTheFifoIsDetected) {
  config_()->wire_out = -1;
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  const auto dropped_before = stats_()->events_dropped;
  // 21 edges (rise, fall, ... rise) arrive before any read: the kernel keeps the first 16 and drops
  // the last 5, so the next edge we see after the drain (a fall) repeats the 16th (a fall).
  const std::uint64_t base = static_cast<std::uint64_t>(monotonic_ns());
  for (int i = 0; i < 21; ++i)
    ASSERT_EQ(drive_(kFakeWireIn, i % 2 == 0 ? 1 : 0, base + 1000u * static_cast<unsigned>(i)), 0);
  EXPECT_EQ(stats_()->events_dropped, dropped_before + 5);
  std::array<GpioEdgeEvent, 64> events{};
  auto n = (*gpio)->read_events(events, 0);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, 16u);
  EXPECT_EQ(events[15].timestamp_ns, static_cast<std::int64_t>(base + 15'000));
  EXPECT_EQ((*gpio)->stats().full_reads, 1u);           // the FIFO was found full: events may have been lost
  ASSERT_EQ(drive_(kFakeWireIn, 0, base + 30'000), 0);  // the line was left high by the burst
  n = (*gpio)->read_events(events, 0);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, 1u);
  EXPECT_EQ(events[0].edge, GpioEdge::falling);
  EXPECT_EQ((*gpio)->stats().repeated_edges, 1u);  // fall after fall: the loss is reported
}

TEST_F(GpiodAgainstFakeGpiochip, WaitTimesOutWithoutEvents) {
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  std::array<GpioEdgeEvent, 4> events{};
  const std::int64_t t0 = monotonic_ns();
  auto n = (*gpio)->read_events(events, 20);
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 0u);
  EXPECT_GE(monotonic_ns() - t0, 15'000'000);
  EXPECT_GE((*gpio)->event_fd(), 0);
}

TEST_F(GpiodAgainstFakeGpiochip, RealtimeStampsOfOldKernelsAreConverted) {
  config_()->realtime_stamps = true;
  auto gpio = open_gpio(wired());
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  const std::int64_t t0 = monotonic_ns();
  ASSERT_TRUE((*gpio)->set_marker(true));
  const std::int64_t t1 = monotonic_ns();
  std::array<GpioEdgeEvent, 4> events{};
  auto n = (*gpio)->read_events(events, 0);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, 1u);
  EXPECT_EQ((*gpio)->stats().realtime_stamps, 1u);
  // Converted to CLOCK_MONOTONIC within the two clocks' read-out skew.
  EXPECT_GE(events[0].timestamp_ns, t0 - 1'000'000);
  EXPECT_LE(events[0].timestamp_ns, t1 + 1'000'000);
}

TEST_F(GpiodAgainstFakeGpiochip, NoLinesConfiguredIsUnsupportedPerCall) {
  GpioConfig c;
  auto gpio = open_gpio(c);
  ASSERT_TRUE(gpio) << gpio.error().to_string();
  EXPECT_EQ((*gpio)->set_marker(true).error().code, ErrorCode::unsupported);
  EXPECT_EQ((*gpio)->event_fd(), -1);
  std::array<GpioEdgeEvent, 1> one{};
  EXPECT_EQ((*gpio)->read_events(one, 0).error().code, ErrorCode::unsupported);
}

}  // namespace
}  // namespace signcom::platform
