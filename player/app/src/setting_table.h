#pragma once
// The one table of player settings (config.cpp): each names its PlayerOptions member, its TOML
// `[table] key`, its flag, its range or choices and its description. options.cpp parses flags with
// it, config.cpp reads and prints TOML with it.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "signcom/app/options.h"
#include "signcom/core/error.h"

namespace signcom::app::detail {

// The member a setting stores into; its type decides the TOML type and the flag's value syntax.
using Member = std::variant<double PlayerOptions::*, std::optional<double> PlayerOptions::*,
                            int PlayerOptions::*, std::size_t PlayerOptions::*, bool PlayerOptions::*,
                            std::string PlayerOptions::*, std::optional<std::string> PlayerOptions::*,
                            std::vector<std::uint32_t> PlayerOptions::*, std::array<int, 4> PlayerOptions::*>;

struct Setting {
  std::string_view table;
  std::string_view key;
  std::string_view flag;  // "" where only a composite flag (--size, --snapshot-at) sets it
  Member member;
  // Numbers (and list items): allowed range; lo excluded when lo_open; hi = infinity: no upper bound.
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;
  std::string_view noun;                      // "a number", "seconds", "an integer": error messages
  std::span<const std::string_view> choices;  // strings: the allowed values; empty: any string
  bool flag_sets = true;                      // booleans: the value the flag stores
  std::string_view doc;
};

std::span<const Setting> setting_table();

// The setting whose flag is `flag`, nullptr when none.
const Setting* find_flag(std::string_view flag);

// "expected <noun> in [lo, hi]" (or "(lo, hi]", ">= lo", "one of a, b or c") for error messages.
std::string expectation(const Setting& s);

// Stores the flag value `text` into `o` (lists: appended). Errors: bad_value, where = the flag,
// "found 'text', expected ...".
Result<void> set_from_text(const Setting& s, std::string_view text, PlayerOptions& o);

// Parses a finite number; nullopt on anything else.
std::optional<double> parse_number(std::string_view s);

}  // namespace signcom::app::detail
