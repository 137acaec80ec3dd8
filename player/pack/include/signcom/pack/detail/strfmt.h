#pragma once
// Internal to signcom::pack and signcom::packer (g++ 12 has no <format>): builds error messages.
// strfmt("a {} b {:#x}", x, y) replaces each {...} in order with the next argument; the specs used
// are "", "x", "#x" and "0Nx" (zero-padded hex of width N) for integers.

#include <cstddef>
#include <iomanip>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>

namespace signcom::pack::detail {

template <class T>
void strfmt_put(std::ostringstream& os, std::string_view spec, const T& v) {
  if constexpr (std::is_integral_v<T>) {
    if (!spec.empty() && spec.back() == 'x') {
      spec.remove_suffix(1);
      if (!spec.empty() && spec.front() == '#') {
        os << "0x";
        spec.remove_prefix(1);
      }
      int width = 0;
      if (!spec.empty() && spec.front() == '0')
        for (char c : spec.substr(1)) width = width * 10 + (c - '0');
      // Widen to 64 bits so that 8-bit values print as numbers.
      const auto u = static_cast<unsigned long long>(static_cast<std::make_unsigned_t<T>>(v));
      os << std::hex << std::setfill('0') << std::setw(width) << u << std::dec << std::setfill(' ');
      return;
    }
    if constexpr (sizeof(T) == 1) {
      os << static_cast<int>(v);
      return;
    }
  }
  os << v;
}

inline void strfmt_rest(std::ostringstream& os, std::string_view pattern) {
  os << pattern;
}

template <class T, class... Rest>
void strfmt_rest(std::ostringstream& os, std::string_view pattern, const T& first, const Rest&... rest) {
  const std::size_t open = pattern.find('{');
  const std::size_t close = open == std::string_view::npos ? open : pattern.find('}', open);
  if (close == std::string_view::npos) {
    os << pattern;
    return;
  }
  os << pattern.substr(0, open);
  std::string_view spec = pattern.substr(open + 1, close - open - 1);
  if (!spec.empty() && spec.front() == ':') spec.remove_prefix(1);
  strfmt_put(os, spec, first);
  strfmt_rest(os, pattern.substr(close + 1), rest...);
}

template <class... Args>
std::string strfmt(std::string_view pattern, const Args&... args) {
  std::ostringstream os;
  os.precision(17);
  strfmt_rest(os, pattern, args...);
  return os.str();
}

}  // namespace signcom::pack::detail
