#pragma once
// Command-line options of signcom-player (docs/player.md).

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "signcom/core/error.h"

namespace signcom::app {

struct PlayerOptions {
  std::string pack;                   // --pack P (required)
  std::optional<std::string> say;     // --say "G1 G2 ..." (story syntax)
  std::optional<std::string> script;  // --script FILE (docs/script.md)
  std::string display = "none";       // --display NAME; only "none" is built so far
  double fps = 60.0;                  // --fps N, in (0, 1000]
  std::optional<double> duration;     // --duration S; default: the timeline's length + 0.5 s
  std::string stats_json;             // --stats-json FILE
  std::string plan_json;              // --plan-json FILE
  bool fingerspell = false;           // --fingerspell
  bool realtime = false;              // --realtime: pace frames by CLOCK_MONOTONIC
  bool help = false;                  // --help
};

// Parses the arguments after the program name. Errors (bad_value, where = "--option"): unknown
// option, missing or malformed value, neither or both of --say and --script, no --pack.
Result<PlayerOptions> parse_options(std::span<const std::string_view> args);

std::string_view usage();

}  // namespace signcom::app
