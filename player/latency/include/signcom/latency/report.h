#pragma once
// The latency report: per gloss, the time from socket receipt to each later stage, and the display's
// own latency from present to light; N and nearest-rank percentiles per stage; CSV, JSON and a
// histogram PNG.
//
// Association (see docs/latency.md): an edge (photodiode or camera) of polarity rise belongs to the
// latest "present marker on" before it, and a fall to the latest "present marker off" before it,
// if it is the first such edge after that present and comes within `window_ns`.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/latency/probe_log.h"

namespace signcom::latency {

enum class Stage : std::uint8_t {
  plan,          // gloss receipt -> plan ready
  sample,        // gloss receipt -> first frame of its sign sampled
  present,       // gloss receipt -> that frame presented (swap return or page flip)
  photon,        // gloss receipt -> photodiode rising edge (gloss-to-photon)
  display_rise,  // present (marker on) -> photodiode rising edge
  display_fall,  // present (marker off) -> photodiode falling edge
  camera,        // gloss receipt -> camera detection of the marker (error bound: one frame period)
};
inline constexpr std::size_t kStageCount = 7;

std::string_view to_string(Stage stage);

// The nearest-rank percentile of sorted values: the smallest value with at least p percent of the
// values at or below it, i.e. sorted[ceil(p / 100 * N) - 1] (sorted[0] for p = 0). Asserts N > 0.
std::int64_t nearest_rank(std::span<const std::int64_t> sorted, double p);

struct StageStats {
  Stage stage = Stage::plan;
  std::size_t n = 0;
  std::int64_t min_ns = 0;
  std::int64_t p50_ns = 0;
  std::int64_t p95_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t max_ns = 0;
  double mean_ns = 0.0;
  std::int64_t error_bound_ns = 0;       // camera: the largest reported bound; others 0 (see the docs)
  std::vector<std::int64_t> samples_ns;  // in gloss order
};

struct GlossRow {
  std::uint64_t id = 0;
  std::string gloss;
  std::array<std::int64_t, kStageCount> ns{};  // -1: the stage was not observed for this gloss
};

struct Report {
  std::array<StageStats, kStageCount> stages;
  std::vector<GlossRow> glosses;
  std::size_t unmatched_edges = 0;  // photodiode or camera edges that belong to no present
  std::string source;               // what the report was made from
};

struct ReportOptions {
  std::int64_t window_ns = 1'000'000'000;
};

Report make_report(std::span<const ProbeEvent> events, const ReportOptions& options = {});

// One row per gloss: id,gloss,<stage>_ms... (empty cells for stages not observed).
std::string report_csv(const Report& report);
// {"source":..,"stages":{"plan":{"n":..,"p50_ms":..,...},...},"unmatched_edges":..}
std::string report_json(const Report& report);
// A human-readable table.
std::string report_text(const Report& report);
// One histogram panel per observed stage on a shared millisecond axis, labelled with a 5x7 font.
Result<void> write_histogram_png(const Report& report, const std::string& path);

// The report command line: LOG [--json] [--png FILE] [--csv FILE]. Reads the probe log, prints the
// per-stage table (or the JSON report with --json) to stdout, writes the histogram PNG and the
// per-gloss CSV. Returns the exit status: 0, 1 (an error, printed to stderr) or 2 (usage).
int report_cli(std::span<const std::string_view> args);

}  // namespace signcom::latency
