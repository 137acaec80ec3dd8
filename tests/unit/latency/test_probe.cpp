// The player-side probe: what it logs and when, the marker schedule, and the GPIO pulse and edges
// (through a scripted Gpio, so that these tests need no fake device).

#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "signcom/latency/probe.h"
#include "signcom/latency/report.h"

namespace signcom::latency {
namespace {

class ScriptedGpio final : public platform::Gpio {
 public:
  Result<void> set_marker(bool high) override {
    marker.push_back(high);
    return {};
  }
  Result<bool> photodiode_value() override { return false; }
  int event_fd() const override { return 0; }
  Result<std::size_t> read_events(std::span<platform::GpioEdgeEvent> out, int) override {
    std::size_t n = 0;
    while (n < out.size() && !queued.empty()) {
      out[n++] = queued.front();
      queued.erase(queued.begin());
    }
    return n;
  }
  platform::GpioStats stats() const override { return {}; }

  std::vector<bool> marker;
  std::vector<platform::GpioEdgeEvent> queued;
};

class LatencyProbeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() / "signcom_probe_test.ndjson").string();
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_;
};

TEST_F(LatencyProbeTest, LogsAGlossThroughToItsPhotodiodeEdges) {
  auto log = ProbeLog::create(path_, 0);
  ASSERT_TRUE(log) << log.error().to_string();
  ScriptedGpio gpio;
  ProbeConfig config;
  config.marker_frames = 2;
  config.marker_pulse_ns = 1000;
  LatencyProbe probe(*log, &gpio, config);

  probe.on_gloss(1, "BONJOUR", 100'000);
  ASSERT_EQ(gpio.marker, std::vector<bool>{true});
  probe.poll(100'500);  // before the pulse ends: stays high
  EXPECT_EQ(gpio.marker.size(), 1u);
  probe.poll(101'000);
  EXPECT_EQ(gpio.marker, (std::vector<bool>{true, false}));
  probe.on_plan(1, 2'000'000);
  // Frame 0 has no sign; frame 1 starts sign 1; the marker is drawn in frames 1 and 2, not 3.
  EXPECT_FALSE(probe.begin_frame(std::nullopt));
  probe.on_present(10'000'000, PresentSource::flip);
  probe.on_frame_sampled(1, 20'000'000);
  EXPECT_TRUE(probe.begin_frame(1));
  probe.on_present(26'000'000, PresentSource::flip);
  EXPECT_TRUE(probe.begin_frame(std::nullopt));
  probe.on_present(42'000'000, PresentSource::flip);
  EXPECT_FALSE(probe.begin_frame(std::nullopt));
  probe.on_present(58'000'000, PresentSource::flip);
  EXPECT_FALSE(probe.begin_frame(std::nullopt));
  probe.on_present(74'000'000, PresentSource::flip);
  gpio.queued = {{30'000'000, platform::GpioEdge::rising}, {63'000'000, platform::GpioEdge::falling}};
  probe.poll(80'000'000);
  EXPECT_EQ(probe.stats().log_errors, 0u);
  EXPECT_EQ(probe.stats().gpio_errors, 0u);

  auto events = read_probe_log(path_);
  ASSERT_TRUE(events) << events.error().to_string();
  // start, gloss, plan, sample, present on, present off, pd rise, pd fall: the frames without a
  // marker change are not logged.
  ASSERT_EQ(events->size(), 8u);
  EXPECT_EQ((*events)[4].kind, EventKind::present);
  EXPECT_EQ((*events)[4].marker, Marker::on);
  EXPECT_EQ((*events)[4].t_ns, 26'000'000);
  EXPECT_EQ((*events)[5].marker, Marker::off);
  EXPECT_EQ((*events)[5].t_ns, 58'000'000);
  EXPECT_EQ((*events)[5].id, 1u);
  const Report r = make_report(*events);
  EXPECT_EQ(r.stages[static_cast<std::size_t>(Stage::photon)].p50_ns, 30'000'000 - 100'000);
  EXPECT_EQ(r.stages[static_cast<std::size_t>(Stage::display_rise)].p50_ns, 4'000'000);
  EXPECT_EQ(r.stages[static_cast<std::size_t>(Stage::display_fall)].p50_ns, 5'000'000);
  EXPECT_EQ(r.stages[static_cast<std::size_t>(Stage::sample)].p50_ns, 20'000'000 - 100'000);
}

TEST_F(LatencyProbeTest, ASignStartingUnderTheMarkerIsCountedAsMerged) {
  auto log = ProbeLog::create(path_, 0);
  ASSERT_TRUE(log);
  ProbeConfig config;
  config.marker_frames = 3;
  LatencyProbe probe(*log, nullptr, config);
  EXPECT_TRUE(probe.begin_frame(1));
  EXPECT_TRUE(probe.begin_frame(2));
  EXPECT_EQ(probe.stats().merged_markers, 1u);
  EXPECT_TRUE(probe.begin_frame(std::nullopt));
  EXPECT_TRUE(probe.begin_frame(std::nullopt));
  EXPECT_FALSE(probe.begin_frame(std::nullopt));
  probe.poll(0);  // without GPIO, nothing to do
}

// A display whose present() returns the page flip of the frame before (FrameTiming::frames_behind 1)
// gives each stamp one frame behind: it must land on that frame's marker state, not the one begun last.
TEST_F(LatencyProbeTest, APresentStampOneFrameBehindBelongsToTheFrameBefore) {
  auto log = ProbeLog::create(path_, 0);
  ASSERT_TRUE(log);
  ProbeConfig config;
  config.marker_frames = 2;
  LatencyProbe probe(*log, nullptr, config);
  // Frame k begins, then present() returns frame k-1's flip time (k x 16 ms here).
  EXPECT_FALSE(probe.begin_frame(std::nullopt));         // frame 0
  probe.on_present(0, PresentSource::flip, 1);           // (no frame before)
  EXPECT_TRUE(probe.begin_frame(5));                     // frame 1: marker on
  probe.on_present(16'000'000, PresentSource::flip, 1);  // frame 0's flip: nothing to log
  EXPECT_TRUE(probe.begin_frame(std::nullopt));          // frame 2
  probe.on_present(32'000'000, PresentSource::flip, 1);  // frame 1's flip: marker on
  EXPECT_FALSE(probe.begin_frame(std::nullopt));         // frame 3: first without the marker
  probe.on_present(48'000'000, PresentSource::flip, 1);  // frame 2's flip
  EXPECT_FALSE(probe.begin_frame(std::nullopt));         // frame 4
  probe.on_present(64'000'000, PresentSource::flip, 1);  // frame 3's flip: marker off
  probe.on_present(64'000'000, PresentSource::flip, 1);  // the same stamp twice logs once
  auto events = read_probe_log(path_);
  ASSERT_TRUE(events) << events.error().to_string();
  ASSERT_EQ(events->size(), 3u);
  EXPECT_EQ((*events)[1].marker, Marker::on);
  EXPECT_EQ((*events)[1].t_ns, 32'000'000);
  EXPECT_EQ((*events)[1].id, 5u);
  EXPECT_EQ((*events)[2].marker, Marker::off);
  EXPECT_EQ((*events)[2].t_ns, 64'000'000);
  EXPECT_EQ((*events)[2].id, 5u);
}

}  // namespace
}  // namespace signcom::latency
