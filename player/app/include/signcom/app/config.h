#pragma once
// The configuration file of signcom-player (docs/kiosk.md "Configuration"): a TOML document with one
// table per area ([pack], [play], [display], [render], [socket], [stream], [watchdog], [probe],
// [gpio], [camera]) holding every setting of PlayerOptions. One table of settings (config.cpp)
// drives the command-line flags, the TOML keys, their defaults, ranges and --print-config.

#include <span>
#include <string>
#include <string_view>

#include "signcom/app/options.h"
#include "signcom/core/error.h"

namespace signcom::app {

// One setting as the documentation sees it: TOML `[table] key`, the flag that sets it ("" where a
// composite flag does: --size sets display.width and display.height, --snapshot-at sets
// render.snapshot_at and render.snapshot) and a one-line description.
struct SettingInfo {
  std::string_view table;
  std::string_view key;
  std::string_view flag;
  std::string_view doc;
};

// Every setting, in the order --print-config prints them.
std::span<const SettingInfo> settings();

// Applies the TOML document `text` (named `source` in errors) onto `options`: keys present replace
// the values there, absent keys leave them. Errors (where = "source:line:col"): TOML syntax (syntax),
// an unknown table or key, a value of the wrong type or out of range, both [play] say and script
// (bad_value); the message names the key and says what was found and what was expected.
Result<void> apply_config(std::string_view text, std::string_view source, PlayerOptions& options);

// Reads the file at `path` and applies it (apply_config); io error where = path when unreadable.
Result<void> load_config(const std::string& path, PlayerOptions& options);

// The configuration `options` holds as a TOML document: every setting with a comment line, optional
// settings that are unset as a commented-out key. apply_config of it onto default PlayerOptions gives
// back `options` (config and print_config and help excepted: they are not settings).
std::string config_to_toml(const PlayerOptions& options);

}  // namespace signcom::app
