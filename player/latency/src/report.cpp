#include "signcom/latency/report.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "raster.h"

namespace signcom::latency {

std::string_view to_string(Stage stage) {
  switch (stage) {
    case Stage::plan:
      return "plan";
    case Stage::sample:
      return "sample";
    case Stage::present:
      return "present";
    case Stage::photon:
      return "photon";
    case Stage::display_rise:
      return "display_rise";
    case Stage::display_fall:
      return "display_fall";
    case Stage::camera:
      return "camera";
  }
  return "?";
}

std::int64_t nearest_rank(std::span<const std::int64_t> sorted, double p) {
  assert(!sorted.empty());
  const auto n = static_cast<double>(sorted.size());
  const double rank = std::ceil(p / 100.0 * n - 1e-9);  // the epsilon keeps 0.95 * 20 at 19, not 20
  const auto index = static_cast<std::size_t>(std::clamp(rank, 1.0, n)) - 1;
  return sorted[index];
}

namespace {

constexpr std::size_t index_of(Stage s) {
  return static_cast<std::size_t>(s);
}

struct PresentMark {
  std::uint64_t id = 0;
  std::int64_t t = 0;
  bool pd_claimed = false;
  bool cam_claimed = false;
};

double ms(std::int64_t ns) {
  return static_cast<double>(ns) / 1e6;
}

std::string fmt_ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

Report make_report(std::span<const ProbeEvent> input, const ReportOptions& options) {
  std::vector<ProbeEvent> events(input.begin(), input.end());
  std::stable_sort(events.begin(), events.end(),
                   [](const ProbeEvent& a, const ProbeEvent& b) { return a.t_ns < b.t_ns; });

  Report report;
  std::map<std::uint64_t, std::size_t> row_of;  // gloss id -> row
  std::map<std::uint64_t, std::int64_t> receipt;
  std::optional<PresentMark> last_on, last_off;
  std::map<std::uint64_t, std::int64_t> camera_error_of;

  auto row = [&](std::uint64_t id) -> GlossRow* {
    const auto it = row_of.find(id);
    return it == row_of.end() ? nullptr : &report.glosses[it->second];
  };
  auto set_once = [](GlossRow* r, Stage s, std::int64_t v) {
    if (r != nullptr && r->ns[index_of(s)] < 0) r->ns[index_of(s)] = v;
  };

  for (const ProbeEvent& e : events) {
    switch (e.kind) {
      case EventKind::start:
        break;
      case EventKind::gloss:
        if (!row_of.contains(e.id)) {
          row_of[e.id] = report.glosses.size();
          GlossRow r;
          r.id = e.id;
          r.gloss = std::string(e.gloss_text());
          r.ns.fill(-1);
          report.glosses.push_back(std::move(r));
          receipt[e.id] = e.t_ns;
        }
        break;
      case EventKind::plan:
      case EventKind::sample:
        if (receipt.contains(e.id)) {
          set_once(row(e.id), e.kind == EventKind::plan ? Stage::plan : Stage::sample,
                   e.t_ns - receipt[e.id]);
        }
        break;
      case EventKind::present:
        if (e.marker == Marker::on) {
          last_on = PresentMark{e.id, e.t_ns};
          if (receipt.contains(e.id)) set_once(row(e.id), Stage::present, e.t_ns - receipt[e.id]);
        } else if (e.marker == Marker::off) {
          last_off = PresentMark{e.id, e.t_ns};
        }
        break;
      case EventKind::photodiode:
      case EventKind::camera: {
        const bool pd = e.kind == EventKind::photodiode;
        std::optional<PresentMark>& mark = e.edge == Edge::rise ? last_on : last_off;
        if (!mark || e.t_ns - mark->t > options.window_ns || (pd ? mark->pd_claimed : mark->cam_claimed)) {
          ++report.unmatched_edges;
          break;
        }
        bool& claimed = pd ? mark->pd_claimed : mark->cam_claimed;
        claimed = true;
        GlossRow* r = row(mark->id);
        if (r == nullptr) {
          ++report.unmatched_edges;
          break;
        }
        const std::int64_t from_receipt = e.t_ns - receipt[mark->id];
        if (pd && e.edge == Edge::rise) {
          set_once(r, Stage::photon, from_receipt);
          set_once(r, Stage::display_rise, e.t_ns - mark->t);
        } else if (pd) {
          set_once(r, Stage::display_fall, e.t_ns - mark->t);
        } else if (e.edge == Edge::rise) {
          set_once(r, Stage::camera, from_receipt);
          camera_error_of[mark->id] = e.error_ns;
        }
        break;
      }
    }
  }

  for (std::size_t s = 0; s < kStageCount; ++s) {
    StageStats& st = report.stages[s];
    st.stage = static_cast<Stage>(s);
    for (const GlossRow& r : report.glosses) {
      if (r.ns[s] >= 0) st.samples_ns.push_back(r.ns[s]);
    }
    st.n = st.samples_ns.size();
    if (st.n == 0) continue;
    std::vector<std::int64_t> sorted = st.samples_ns;
    std::sort(sorted.begin(), sorted.end());
    st.min_ns = sorted.front();
    st.max_ns = sorted.back();
    st.p50_ns = nearest_rank(sorted, 50);
    st.p95_ns = nearest_rank(sorted, 95);
    st.p99_ns = nearest_rank(sorted, 99);
    double sum = 0;
    for (const std::int64_t v : sorted) sum += static_cast<double>(v);
    st.mean_ns = sum / static_cast<double>(st.n);
  }
  for (const auto& [id, err] : camera_error_of) {
    StageStats& cam = report.stages[index_of(Stage::camera)];
    cam.error_bound_ns = std::max(cam.error_bound_ns, err);
  }
  return report;
}

std::string report_csv(const Report& report) {
  std::string out = "id,gloss";
  for (std::size_t s = 0; s < kStageCount; ++s)
    out += "," + std::string(to_string(static_cast<Stage>(s))) + "_ms";
  out += "\n";
  for (const GlossRow& r : report.glosses) {
    out += std::to_string(r.id) + ",";
    if (r.gloss.find_first_of(",\"\n") != std::string::npos) {
      out += '"';
      for (const char c : r.gloss) out += c == '"' ? std::string("\"\"") : std::string(1, c);
      out += '"';
    } else {
      out += r.gloss;
    }
    for (const std::int64_t v : r.ns) out += "," + (v >= 0 ? fmt_ms(ms(v)) : std::string());
    out += "\n";
  }
  return out;
}

std::string report_json(const Report& report) {
  nlohmann::ordered_json j;
  j["source"] = report.source;
  j["unit"] = "ms";
  j["percentiles"] = "nearest-rank";
  j["glosses"] = report.glosses.size();
  j["unmatched_edges"] = report.unmatched_edges;
  nlohmann::ordered_json stages = nlohmann::ordered_json::object();
  for (const StageStats& st : report.stages) {
    nlohmann::ordered_json s;
    s["n"] = st.n;
    if (st.n > 0) {
      auto r3 = [](double v) { return std::round(v * 1000.0) / 1000.0; };
      s["min_ms"] = r3(ms(st.min_ns));
      s["p50_ms"] = r3(ms(st.p50_ns));
      s["p95_ms"] = r3(ms(st.p95_ns));
      s["p99_ms"] = r3(ms(st.p99_ns));
      s["max_ms"] = r3(ms(st.max_ns));
      s["mean_ms"] = r3(st.mean_ns / 1e6);
      s["error_bound_ms"] = r3(ms(st.error_bound_ns));
    }
    stages[std::string(to_string(st.stage))] = s;
  }
  j["stages"] = stages;
  return j.dump(2) + "\n";
}

std::string report_text(const Report& report) {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "%-13s %5s %9s %9s %9s %9s %9s\n", "stage", "N", "p50 ms", "p95 ms",
                "p99 ms", "max ms", "+/- ms");
  out += line;
  for (const StageStats& st : report.stages) {
    if (st.n == 0) {
      std::snprintf(line, sizeof line, "%-13s %5zu\n", to_string(st.stage).data(), st.n);
    } else {
      std::snprintf(line, sizeof line, "%-13s %5zu %9.3f %9.3f %9.3f %9.3f %9.3f\n",
                    to_string(st.stage).data(), st.n, ms(st.p50_ns), ms(st.p95_ns), ms(st.p99_ns),
                    ms(st.max_ns), ms(st.error_bound_ns));
    }
    out += line;
  }
  std::snprintf(line, sizeof line, "glosses %zu, unmatched edges %zu\n", report.glosses.size(),
                report.unmatched_edges);
  out += line;
  return out;
}

namespace {

// 1, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten, at least `v`: ten ticks stay round numbers.
double nice_ceiling(double v) {
  if (v <= 0) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (const double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0}) {
    if (m * p >= v) return m * p;
  }
  return 10.0 * p;
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

Result<void> write_histogram_png(const Report& report, const std::string& path) {
  std::vector<const StageStats*> shown;
  double lo = 0.0, hi = 0.0;
  for (const StageStats& st : report.stages) {
    if (st.n == 0) continue;
    shown.push_back(&st);
    lo = std::min(lo, ms(st.min_ns));
    hi = std::max(hi, ms(st.max_ns));
  }
  constexpr int kWidth = 800, kPanel = 130, kHeader = 30, kLeft = 50, kRight = 20, kBins = 60;
  const int height = kHeader + kPanel * std::max<int>(1, static_cast<int>(shown.size()));
  const Rgb white{255, 255, 255}, black{0, 0, 0}, grey{200, 200, 200}, bar{70, 110, 180};
  const Rgb p50c{0, 150, 0}, p95c{230, 140, 0}, p99c{200, 0, 0};
  Canvas canvas(kWidth, height, white);
  canvas.draw_text(10, 8, "SIGNCOM LATENCY (MS, NEAREST-RANK PERCENTILES)", 2, black);
  if (shown.empty()) {
    canvas.draw_text(10, kHeader + 20, "NO STAGE OBSERVED", 2, black);
    return canvas.write_png(path);
  }
  const double x_hi = nice_ceiling(hi);
  const double x_lo = lo < 0 ? -nice_ceiling(-lo) : 0.0;
  const int plot_w = kWidth - kLeft - kRight;
  auto x_of = [&](double v) {
    return kLeft + static_cast<int>(std::lround((v - x_lo) / (x_hi - x_lo) * plot_w));
  };
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const StageStats& st = *shown[i];
    const int top = kHeader + static_cast<int>(i) * kPanel;
    const int plot_top = top + 22, plot_bottom = top + kPanel - 24;
    char title[160];
    std::snprintf(title, sizeof title, "%s N=%zu P50=%.2f P95=%.2f P99=%.2f MAX=%.2f",
                  to_string(st.stage).data(), st.n, ms(st.p50_ns), ms(st.p95_ns), ms(st.p99_ns),
                  ms(st.max_ns));
    std::string text = title;
    if (st.error_bound_ns > 0) {
      char bound[48];
      std::snprintf(bound, sizeof bound, " +/-%.2f", ms(st.error_bound_ns));
      text += bound;
    }
    canvas.draw_text(kLeft, top + 6, text, 2, black);
    canvas.fill_rect(kLeft, plot_bottom, kLeft + plot_w, plot_bottom + 1, black);
    for (int t = 0; t <= 10; ++t) {
      const double v = x_lo + (x_hi - x_lo) * t / 10.0;
      const int x = x_of(v);
      canvas.fill_rect(x, plot_bottom, x + 1, plot_bottom + 4, black);
      if (t < 10) canvas.fill_rect(x, plot_top, x + 1, plot_bottom, grey);
      const std::string label = tick_label(v);
      canvas.draw_text(x - Canvas::text_width(label, 1) / 2, plot_bottom + 7, label, 1, black);
    }
    std::array<int, kBins> counts{};
    for (const std::int64_t v : st.samples_ns) {
      const double f = (ms(v) - x_lo) / (x_hi - x_lo);
      counts[static_cast<std::size_t>(std::clamp(static_cast<int>(f * kBins), 0, kBins - 1))] += 1;
    }
    const int peak = std::max(1, *std::max_element(counts.begin(), counts.end()));
    canvas.draw_text(4, plot_top, std::to_string(peak), 1, black);  // the tallest bar's count
    for (int b = 0; b < kBins; ++b) {
      const int x0 = kLeft + b * plot_w / kBins, x1 = kLeft + (b + 1) * plot_w / kBins - 1;
      const int h = counts[static_cast<std::size_t>(b)] * (plot_bottom - plot_top) / peak;
      canvas.fill_rect(x0, plot_bottom - h, x1, plot_bottom, bar);
    }
    for (const auto& [value, color] :
         {std::pair{st.p50_ns, p50c}, std::pair{st.p95_ns, p95c}, std::pair{st.p99_ns, p99c}}) {
      const int x = x_of(ms(value));
      canvas.fill_rect(x, plot_top, x + 2, plot_bottom, color);
    }
  }
  return canvas.write_png(path);
}

}  // namespace signcom::latency
