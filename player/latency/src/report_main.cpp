// signcom-latency-report LOG [--json] [--png FILE] [--csv FILE]: reads a probe log and prints the
// per-stage table (or the JSON report with --json), and writes the histogram PNG and per-gloss CSV.

#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>

#include "signcom/latency/report.h"

int main(int argc, char** argv) {
  std::string log, png, csv;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--json") {
      json = true;
    } else if ((arg == "--png" || arg == "--csv") && i + 1 < argc) {
      (arg == "--png" ? png : csv) = argv[++i];
    } else if (!arg.starts_with("--") && log.empty()) {
      log = arg;
    } else {
      std::fprintf(stderr, "usage: signcom-latency-report LOG [--json] [--png FILE] [--csv FILE]\n");
      return 2;
    }
  }
  if (log.empty()) {
    std::fprintf(stderr, "usage: signcom-latency-report LOG [--json] [--png FILE] [--csv FILE]\n");
    return 2;
  }
  auto events = signcom::latency::read_probe_log(log);
  if (!events) {
    std::fprintf(stderr, "signcom-latency-report: %s\n", events.error().to_string().c_str());
    return 1;
  }
  signcom::latency::Report report = signcom::latency::make_report(*events);
  report.source = log;
  const std::string out = json ? signcom::latency::report_json(report) : signcom::latency::report_text(report);
  std::fputs(out.c_str(), stdout);
  if (!png.empty()) {
    if (auto r = signcom::latency::write_histogram_png(report, png); !r) {
      std::fprintf(stderr, "signcom-latency-report: %s\n", r.error().to_string().c_str());
      return 1;
    }
  }
  if (!csv.empty()) {
    std::ofstream f(csv, std::ios::binary);
    f << signcom::latency::report_csv(report);
    if (!f) {
      std::fprintf(stderr, "signcom-latency-report: cannot write %s\n", csv.c_str());
      return 1;
    }
  }
  return 0;
}
