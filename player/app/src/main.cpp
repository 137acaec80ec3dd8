// signcom-player: options in options.cpp (the configuration file in config.cpp), the frame loop in
// frame_loop.cpp, assembly in player.cpp.

#include <iostream>
#include <string_view>
#include <vector>

#include "signcom/app/config.h"
#include "signcom/app/player.h"
#include "signcom/app/render_sink.h"
#include "signcom/latency/report.h"

int main(int argc, char** argv) {
  std::vector<std::string_view> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "latency-report")
    return signcom::latency::report_cli(std::span<const std::string_view>(args).subspan(1));
  if (!args.empty() && args[0] == "side-by-side")
    return signcom::app::side_by_side_cli(std::span<const std::string_view>(args).subspan(1), std::cout,
                                          std::cerr);
  auto options = signcom::app::parse_options(args);
  if (!options) {
    std::cerr << "signcom-player: " << options.error().to_string() << '\n';
    // A usage mistake gets the usage; a missing pack has its own advice.
    if (options.error().code == signcom::ErrorCode::not_found)
      std::cerr << "(signcom-player --help lists the options)\n";
    else
      std::cerr << signcom::app::usage();
    return 1;
  }
  if (options->help) {
    std::cout << signcom::app::usage();
    return 0;
  }
  if (options->print_config) {  // the effective configuration (file, then flags) as TOML
    std::cout << signcom::app::config_to_toml(*options);
    return 0;
  }
  if (options->describe_avatar) return signcom::app::describe_avatar(*options, std::cout, std::cerr);
  return signcom::app::run_player(*options, std::cout, std::cerr);
}
