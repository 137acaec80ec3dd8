#pragma once
// strfmt: the project's one small stand-in for std::format (g++ 12 has no <format>), for error
// messages and other text off the hot paths (it allocates).
//
// strfmt("a {} b {:#x}", x, y) replaces each "{...}" of `pattern`, in order, with the next
// argument. Specs (after an optional ':'):
//   ""     the value: as operator<< prints it, except that `signed char` / `unsigned char`
//          (std::int8_t, std::uint8_t) print as numbers and float / double print in the shortest
//          form that reads back to the same value (std::to_chars), so 0.1 prints "0.1";
//   "x"    an integer in lower-case hexadecimal ("#x": with a "0x" prefix; "0Nx", e.g. "08x":
//          zero-padded to N digits); negative values print as their two's complement of the
//          argument's width. On a non-integer the spec is ignored.
// A "{" without a matching "}" and placeholders beyond the arguments stay as written; arguments
// beyond the placeholders are dropped.

#include <charconv>
#include <cstddef>
#include <iomanip>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace signcom {

namespace strfmt_detail {

template <class T>
void put(std::ostringstream& os, std::string_view spec, const T& v) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (!spec.empty() && spec.back() == 'x') {
      spec.remove_suffix(1);
      if (!spec.empty() && spec.front() == '#') {
        os << "0x";
        spec.remove_prefix(1);
      }
      int width = 0;
      if (!spec.empty() && spec.front() == '0') {
        for (char c : spec.substr(1)) {
          if (c < '0' || c > '9') break;
          width = width * 10 + (c - '0');
        }
      }
      // Widened to 64 bits so that 8-bit values print as numbers.
      const auto u = static_cast<unsigned long long>(static_cast<std::make_unsigned_t<T>>(v));
      os << std::hex << std::setfill('0') << std::setw(width) << u << std::dec << std::setfill(' ');
      return;
    }
    if constexpr (std::is_same_v<T, signed char> || std::is_same_v<T, unsigned char>) {
      os << static_cast<int>(v);
      return;
    }
  }
  if constexpr (std::is_same_v<T, float> || std::is_same_v<T, double>) {
    char buf[64];
    const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
    if (r.ec == std::errc{}) {
      os << std::string_view(buf, static_cast<std::size_t>(r.ptr - buf));
      return;
    }
  }
  os << v;
}

inline void rest(std::ostringstream& os, std::string_view pattern) {
  os << pattern;
}

template <class T, class... Rest>
void rest(std::ostringstream& os, std::string_view pattern, const T& first, const Rest&... others) {
  const std::size_t open = pattern.find('{');
  const std::size_t close = open == std::string_view::npos ? open : pattern.find('}', open);
  if (close == std::string_view::npos) {
    os << pattern;
    return;
  }
  os << pattern.substr(0, open);
  std::string_view spec = pattern.substr(open + 1, close - open - 1);
  if (!spec.empty() && spec.front() == ':') spec.remove_prefix(1);
  put(os, spec, first);
  rest(os, pattern.substr(close + 1), others...);
}

}  // namespace strfmt_detail

// Formats `pattern` with `args` as described at the top of this header.
template <class... Args>
std::string strfmt(std::string_view pattern, const Args&... args) {
  std::ostringstream os;
  strfmt_detail::rest(os, pattern, args...);
  return os.str();
}

}  // namespace signcom
