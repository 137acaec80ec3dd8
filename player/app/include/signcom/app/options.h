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
  // Rendering (display other than none; docs/player.md "Rendering").
  int width = 640;                    // --size WxH
  int height = 480;
  std::string avatar;                 // --avatar FILE.glb (empty: default_avatar_path())
  std::string out_y4m;                // --out FILE.y4m: every frame
  std::string strip;                  // --strip FILE.png: a contact sheet of --strip-frames frames
  int strip_frames = 8;               // --strip-frames N, in [1, 64]
  std::optional<double> snapshot_at;  // --snapshot-at SECONDS FILE.png
  std::string snapshot;
  std::optional<std::string> gltf_animation;  // --gltf-animation NAME|INDEX: no pack needed
  std::string camera = "upper_body";  // --camera upper_body|face|full_body
  std::optional<std::string> socket;  // --socket PATH: the recognizer socket (docs/protocol.md); then
                                      // --say and --script are optional
};

// Parses the arguments after the program name. Errors (bad_value, where = "--option"): unknown
// option, missing or malformed value, neither or both of --say and --script, no --pack (neither
// is needed with --gltf-animation).
Result<PlayerOptions> parse_options(std::span<const std::string_view> args);

std::string_view usage();

}  // namespace signcom::app
