// `signcom-player latency-report` and signcom-latency-report (report.h: report_cli).

#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>

#include "signcom/latency/report.h"

namespace signcom::latency {

int report_cli(std::span<const std::string_view> args) {
  std::string log, png, csv;
  bool json = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view arg = args[i];
    if (arg == "--json") {
      json = true;
    } else if ((arg == "--png" || arg == "--csv") && i + 1 < args.size()) {
      (arg == "--png" ? png : csv) = std::string(args[++i]);
    } else if (!arg.starts_with("--") && log.empty()) {
      log = arg;
    } else {
      std::fprintf(stderr, "usage: latency-report LOG [--json] [--png FILE] [--csv FILE]\n");
      return 2;
    }
  }
  if (log.empty()) {
    std::fprintf(stderr, "usage: latency-report LOG [--json] [--png FILE] [--csv FILE]\n");
    return 2;
  }
  auto events = read_probe_log(log);
  if (!events) {
    std::fprintf(stderr, "latency-report: %s\n", events.error().to_string().c_str());
    return 1;
  }
  Report report = make_report(*events);
  report.source = log;
  const std::string out = json ? report_json(report) : report_text(report);
  std::fputs(out.c_str(), stdout);
  if (!png.empty()) {
    if (auto r = write_histogram_png(report, png); !r) {
      std::fprintf(stderr, "latency-report: %s\n", r.error().to_string().c_str());
      return 1;
    }
  }
  if (!csv.empty()) {
    std::ofstream f(csv, std::ios::binary);
    f << report_csv(report);
    if (!f) {
      std::fprintf(stderr, "latency-report: cannot write %s\n", csv.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace signcom::latency
