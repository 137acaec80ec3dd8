#include "args.h"

#include <cctype>
#include <charconv>

namespace signcom::tool {

Result<Args> Args::parse(const std::vector<std::string>& argv, const std::set<std::string>& flags,
                         const std::set<std::string>& options) {
  Args a;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& s = argv[i];
    // "--key", "--key=value", and one-letter short options "-o".
    const bool is_long = s.size() > 2 && s.rfind("--", 0) == 0;
    const bool is_short = s.size() == 2 && s[0] == '-' && std::isalpha(static_cast<unsigned char>(s[1]));
    if (!is_long && !is_short) {
      a.positionals_.push_back(s);
      continue;
    }
    std::string key = s.substr(is_long ? 2 : 1);
    std::optional<std::string> inline_value;
    if (const auto eq = key.find('='); eq != std::string::npos) {
      inline_value = key.substr(eq + 1);
      key.resize(eq);
    }
    if (flags.contains(key)) {
      if (inline_value)
        return fail(ErrorCode::bad_value, "--" + key,
                    "this flag takes no value, found '" + *inline_value + "'");
      a.flags_.insert(key);
    } else if (options.contains(key)) {
      if (!inline_value) {
        if (i + 1 >= argv.size())
          return fail(ErrorCode::bad_value, "--" + key, "expected a value after the option");
        inline_value = argv[++i];
      }
      a.options_.emplace(key, *inline_value);
    } else {
      return fail(ErrorCode::bad_value, s, "unknown option");
    }
  }
  return a;
}

std::optional<std::string> Args::value(std::string_view option) const {
  const auto range = options_.equal_range(std::string(option));
  if (range.first == range.second) return std::nullopt;
  return std::prev(range.second)->second;  // the last one wins
}

std::vector<std::string> Args::values(std::string_view option) const {
  std::vector<std::string> out;
  const auto range = options_.equal_range(std::string(option));
  for (auto it = range.first; it != range.second; ++it) out.push_back(it->second);
  return out;
}

Result<std::optional<long long>> Args::integer(std::string_view option, long long lo, long long hi) const {
  const auto v = value(option);
  if (!v) return std::optional<long long>{};
  long long n = 0;
  const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), n);
  if (ec != std::errc{} || ptr != v->data() + v->size() || n < lo || n > hi)
    return fail(ErrorCode::bad_value, "--" + std::string(option),
                "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found '" +
                    *v + "'");
  return std::optional<long long>{n};
}

}  // namespace signcom::tool
