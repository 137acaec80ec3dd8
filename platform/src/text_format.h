#pragma once
// A small stand-in for std::format (g++ 12 has no <format>): "{}" inserts the next argument with
// operator<<, "{:x}" in hexadecimal. Used for error messages only.

#include <sstream>
#include <string>
#include <string_view>

namespace signcom::platform::detail {

inline void format_rest(std::ostringstream& out, std::string_view fmt) { out << fmt; }

template <class T, class... Rest>
void format_rest(std::ostringstream& out, std::string_view fmt, const T& value, const Rest&... rest) {
  const std::size_t open = fmt.find('{');
  if (open == std::string_view::npos) {
    out << fmt;
    return;
  }
  const std::size_t close = fmt.find('}', open);
  if (close == std::string_view::npos) {
    out << fmt;
    return;
  }
  out << fmt.substr(0, open);
  const std::string_view spec = fmt.substr(open + 1, close - open - 1);
  if (spec == ":x") {
    out << std::hex << value << std::dec;
  } else {
    out << value;
  }
  format_rest(out, fmt.substr(close + 1), rest...);
}

template <class... Args>
std::string format(std::string_view fmt, const Args&... args) {
  std::ostringstream out;
  format_rest(out, fmt, args...);
  return out.str();
}

}  // namespace signcom::platform::detail
