// signcom-latency-report LOG [--json] [--png FILE] [--csv FILE]: the same as
// `signcom-player latency-report` (report.h: report_cli).

#include <string_view>
#include <vector>

#include "signcom/latency/report.h"

int main(int argc, char** argv) {
  const std::vector<std::string_view> args(argv + 1, argv + argc);
  return signcom::latency::report_cli(args);
}
