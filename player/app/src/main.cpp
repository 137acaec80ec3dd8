// signcom-player: options in options.cpp, the frame loop in frame_loop.cpp, assembly in player.cpp.

#include <iostream>
#include <string_view>
#include <vector>

#include "signcom/app/player.h"

int main(int argc, char** argv) {
  std::vector<std::string_view> args(argv + 1, argv + argc);
  auto options = signcom::app::parse_options(args);
  if (!options) {
    std::cerr << "signcom-player: " << options.error().to_string() << '\n' << signcom::app::usage();
    return 1;
  }
  if (options->help) {
    std::cout << signcom::app::usage();
    return 0;
  }
  return signcom::app::run_player(*options, std::cout, std::cerr);
}
