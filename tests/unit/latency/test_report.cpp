// The latency report: nearest-rank percentiles against hand-computed values, stage association of
// edges to presents, CSV/JSON output, and the histogram PNG and its 5x7 font.

#include <png.h>

#include <cstdio>
#include <filesystem>
#include <numeric>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "raster.h"
#include "signcom/latency/report.h"

namespace signcom::latency {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(LatencyReport, NearestRankByHand) {
  // 1..20: p50 = value at rank ceil(10) = 10; p95 at rank ceil(19) = 19; p99 at ceil(19.8) = 20.
  std::vector<std::int64_t> v(20);
  std::iota(v.begin(), v.end(), 1);
  EXPECT_EQ(nearest_rank(v, 50), 10);
  EXPECT_EQ(nearest_rank(v, 95), 19);
  EXPECT_EQ(nearest_rank(v, 99), 20);
  EXPECT_EQ(nearest_rank(v, 100), 20);
  EXPECT_EQ(nearest_rank(v, 0), 1);
  // 1..100: p99 at rank 99.
  std::vector<std::int64_t> w(100);
  std::iota(w.begin(), w.end(), 1);
  EXPECT_EQ(nearest_rank(w, 99), 99);
  EXPECT_EQ(nearest_rank(w, 95), 95);
  // {1,1,3,4,5}: p50 at rank ceil(2.5) = 3 -> 3; p95 at ceil(4.75) = 5 -> 5.
  const std::vector<std::int64_t> x = {1, 1, 3, 4, 5};
  EXPECT_EQ(nearest_rank(x, 50), 3);
  EXPECT_EQ(nearest_rank(x, 95), 5);
  const std::vector<std::int64_t> one = {42};
  EXPECT_EQ(nearest_rank(one, 99), 42);
}

// Gloss k (k = 1..n) received at k seconds; plan after plan_ms[k-1]; sample 1 ms after the plan;
// marker on 10 ms after sampling; photodiode rise `display` ms later; marker off 50 ms after on,
// photodiode fall 6 ms later; camera rise 20 ms after the present, error bound 33 ms.
std::vector<ProbeEvent> scenario(const std::vector<std::int64_t>& plan_ms, std::int64_t display_ms) {
  std::vector<ProbeEvent> ev;
  ProbeEvent start;
  ev.push_back(start);
  for (std::size_t i = 0; i < plan_ms.size(); ++i) {
    const std::uint64_t id = i + 1;
    const std::int64_t t0 = static_cast<std::int64_t>(id) * 1000 * kMs;
    auto add = [&](EventKind kind, std::int64_t t) -> ProbeEvent& {
      ProbeEvent e;
      e.kind = kind;
      e.t_ns = t;
      e.id = id;
      ev.push_back(e);
      return ev.back();
    };
    add(EventKind::gloss, t0).set_gloss("G" + std::to_string(id));
    const std::int64_t plan = t0 + plan_ms[i] * kMs;
    add(EventKind::plan, plan);
    add(EventKind::sample, plan + kMs);
    const std::int64_t on = plan + 11 * kMs;
    ProbeEvent& p = add(EventKind::present, on);
    p.marker = Marker::on;
    p.source = PresentSource::flip;
    add(EventKind::photodiode, on + display_ms * kMs).edge = Edge::rise;
    ProbeEvent& off = add(EventKind::present, on + 50 * kMs);
    off.marker = Marker::off;
    add(EventKind::photodiode, on + 56 * kMs).edge = Edge::fall;
    ProbeEvent& cam = add(EventKind::camera, on + 20 * kMs);
    cam.error_ns = 33 * kMs;
  }
  return ev;
}

TEST(LatencyReport, StagesByHand) {
  const Report r = make_report(scenario({3, 1, 4, 1, 5}, 7));
  ASSERT_EQ(r.glosses.size(), 5u);
  EXPECT_EQ(r.unmatched_edges, 0u);
  const StageStats& plan = r.stages[static_cast<std::size_t>(Stage::plan)];
  EXPECT_EQ(plan.n, 5u);
  EXPECT_EQ(plan.min_ns, 1 * kMs);
  EXPECT_EQ(plan.p50_ns, 3 * kMs);
  EXPECT_EQ(plan.p95_ns, 5 * kMs);
  EXPECT_EQ(plan.p99_ns, 5 * kMs);
  EXPECT_EQ(plan.max_ns, 5 * kMs);
  EXPECT_DOUBLE_EQ(plan.mean_ns, 2.8 * kMs);
  // present = plan + 11 ms: {14, 12, 15, 12, 16} -> sorted {12, 12, 14, 15, 16}.
  const StageStats& present = r.stages[static_cast<std::size_t>(Stage::present)];
  EXPECT_EQ(present.p50_ns, 14 * kMs);
  EXPECT_EQ(present.max_ns, 16 * kMs);
  // photon = present + 7 ms.
  const StageStats& photon = r.stages[static_cast<std::size_t>(Stage::photon)];
  EXPECT_EQ(photon.n, 5u);
  EXPECT_EQ(photon.p50_ns, 21 * kMs);
  const StageStats& rise = r.stages[static_cast<std::size_t>(Stage::display_rise)];
  EXPECT_EQ(rise.p99_ns, 7 * kMs);
  const StageStats& fall = r.stages[static_cast<std::size_t>(Stage::display_fall)];
  EXPECT_EQ(fall.n, 5u);
  EXPECT_EQ(fall.p50_ns, 6 * kMs);
  const StageStats& cam = r.stages[static_cast<std::size_t>(Stage::camera)];
  EXPECT_EQ(cam.p50_ns, 34 * kMs);
  EXPECT_EQ(cam.error_bound_ns, 33 * kMs);
  EXPECT_EQ(r.glosses[1].ns[static_cast<std::size_t>(Stage::sample)], 2 * kMs);
}

TEST(LatencyReport, EdgesWithoutAPresentOrTwiceAreUnmatched) {
  std::vector<ProbeEvent> ev = scenario({2}, 5);
  ProbeEvent stray;
  stray.kind = EventKind::photodiode;
  stray.t_ns = 10;  // before any present
  ev.push_back(stray);
  ProbeEvent second = stray;
  second.t_ns = 1000 * kMs + 2 * kMs + 11 * kMs + 8 * kMs;  // a second rise after the same present
  ev.push_back(second);
  ProbeEvent late = stray;
  late.edge = Edge::fall;
  late.t_ns = 5000 * kMs;  // beyond the window after the off present
  ev.push_back(late);
  const Report r = make_report(ev);
  EXPECT_EQ(r.unmatched_edges, 3u);
  EXPECT_EQ(r.stages[static_cast<std::size_t>(Stage::display_rise)].p50_ns, 5 * kMs);  // the first rise
}

TEST(LatencyReport, MissingStagesAreEmptyCells) {
  std::vector<ProbeEvent> ev;
  ProbeEvent g;
  g.kind = EventKind::gloss;
  g.id = 9;
  g.t_ns = 0;
  g.set_gloss("A,B");
  ev.push_back(g);
  ProbeEvent p = g;
  p.kind = EventKind::plan;
  p.t_ns = 1500000;
  ev.push_back(p);
  const Report r = make_report(ev);
  EXPECT_EQ(r.stages[static_cast<std::size_t>(Stage::photon)].n, 0u);
  EXPECT_EQ(report_csv(r),
            "id,gloss,plan_ms,sample_ms,present_ms,photon_ms,display_rise_ms,display_fall_ms,camera_ms\n"
            "9,\"A,B\",1.500,,,,,,\n");
  const auto j = nlohmann::json::parse(report_json(r));
  EXPECT_EQ(j["stages"]["plan"]["n"], 1);
  EXPECT_DOUBLE_EQ(j["stages"]["plan"]["p99_ms"].get<double>(), 1.5);
  EXPECT_FALSE(j["stages"]["photon"].contains("p50_ms"));
  EXPECT_NE(report_text(r).find("plan"), std::string::npos);
}

TEST(LatencyReport, JsonHasEveryStage) {
  Report r = make_report(scenario({3, 1, 4, 1, 5}, 7));
  r.source = "unit";
  const auto j = nlohmann::json::parse(report_json(r));
  EXPECT_EQ(j["source"], "unit");
  EXPECT_EQ(j["percentiles"], "nearest-rank");
  for (std::size_t s = 0; s < kStageCount; ++s) {
    const std::string name(to_string(static_cast<Stage>(s)));
    ASSERT_TRUE(j["stages"].contains(name)) << name;
    EXPECT_EQ(j["stages"][name]["n"], 5) << name;
  }
  EXPECT_DOUBLE_EQ(j["stages"]["camera"]["error_bound_ms"].get<double>(), 33.0);
}

TEST(LatencyReport, FontDrawsGlyphPixels) {
  Canvas c(20, 10, {255, 255, 255});
  const int end = c.draw_text(1, 1, "1", 1, {0, 0, 0});
  EXPECT_EQ(end, 7);
  // '1' rows: 0x04 0x0C 0x04 ... 0x0E: column 2 is set on every row, column 0 only on the last.
  for (int row = 0; row < 7; ++row) EXPECT_EQ(c.pixel(1 + 2, 1 + row).r, 0) << row;
  EXPECT_EQ(c.pixel(1, 1).r, 255);
  EXPECT_EQ(c.pixel(1 + 1, 1 + 6).r, 0);
  // Lower case draws as upper case; unknown characters as a space.
  Canvas a(20, 10, {255, 255, 255}), b(20, 10, {255, 255, 255});
  a.draw_text(0, 0, "p", 1, {0, 0, 0});
  b.draw_text(0, 0, "P", 1, {0, 0, 0});
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 20; ++x) ASSERT_EQ(a.pixel(x, y).r, b.pixel(x, y).r);
  }
}

TEST(LatencyReport, HistogramPngIsReadableBack) {
  const Report r = make_report(scenario({3, 1, 4, 1, 5, 9, 2, 6}, 7));
  const std::string path = (std::filesystem::temp_directory_path() / "signcom_latency_hist.png").string();
  ASSERT_TRUE(write_histogram_png(r, path));
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&image, path.c_str()));
  EXPECT_EQ(image.width, 800u);
  EXPECT_EQ(image.height, 30u + 130u * kStageCount);  // one panel per observed stage
  png_image_free(&image);
  std::filesystem::remove(path);
  EXPECT_FALSE(write_histogram_png(r, "/nonexistent-dir/h.png"));
}

}  // namespace
}  // namespace signcom::latency
