// FrameTimes (frame_times.h): bounded storage for per-frame durations over a day-long session,
// percentiles over the last window, the maximum over everything.

#include "signcom/app/frame_times.h"

#include <gtest/gtest.h>

namespace signcom::app {
namespace {

TEST(FrameTimes, StorageIsBoundedWhateverTheRunLength) {
  const FrameTimes day(std::uint64_t{86400} * 60);  // a socket session at 60 Hz
  EXPECT_EQ(day.capacity(), FrameTimes::kWindow);
  const FrameTimes short_run(10);
  EXPECT_EQ(short_run.capacity(), 10u);
  const FrameTimes unknown(0);
  EXPECT_EQ(unknown.capacity(), 1u);
  EXPECT_EQ(unknown.count(), 0u);
  EXPECT_EQ(unknown.percentile(0.5), 0.0);
  EXPECT_EQ(unknown.max(), 0.0);
}

TEST(FrameTimes, PercentilesByNearestRank) {
  FrameTimes t(100);
  for (int i = 100; i >= 1; --i) t.add(static_cast<float>(i));  // order must not matter
  EXPECT_EQ(t.count(), 100u);
  EXPECT_EQ(t.percentile(0.0), 1.0);
  EXPECT_EQ(t.percentile(0.5), 50.0);
  EXPECT_EQ(t.percentile(0.99), 99.0);
  EXPECT_EQ(t.percentile(1.0), 100.0);
  EXPECT_EQ(t.max(), 100.0);
}

TEST(FrameTimes, TheWindowSlidesAndTheMaximumStays) {
  FrameTimes t(4);
  t.add(1000.0f);  // an early spike: gone from the window, kept as the maximum
  for (int i = 0; i < 8; ++i) t.add(static_cast<float>(i));
  EXPECT_EQ(t.count(), 9u);
  EXPECT_EQ(t.percentile(0.0), 4.0);  // the window holds 4, 5, 6, 7
  EXPECT_EQ(t.percentile(1.0), 7.0);
  EXPECT_EQ(t.max(), 1000.0);
  t.reset();  // the socket's `stats` with reset: a new window, a new maximum
  EXPECT_EQ(t.count(), 0u);
  EXPECT_EQ(t.percentile(0.5), 0.0);
  EXPECT_EQ(t.max(), 0.0);
  t.add(3.0f);
  EXPECT_EQ(t.percentile(1.0), 3.0);
  EXPECT_EQ(t.max(), 3.0);
}

}  // namespace
}  // namespace signcom::app
