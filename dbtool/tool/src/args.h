#pragma once
// A small command-line parser for the dbtool subcommands: positionals, `--flag`, `--key VALUE`
// (repeatable), and `--key=VALUE`. Unknown options are an error naming them.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::tool {

class Args {
 public:
  // `flags` take no value; `options` take one value each time they appear.
  static Result<Args> parse(const std::vector<std::string>& argv, const std::set<std::string>& flags,
                            const std::set<std::string>& options);

  const std::vector<std::string>& positionals() const { return positionals_; }
  bool has(std::string_view flag) const { return flags_.contains(std::string(flag)); }
  std::optional<std::string> value(std::string_view option) const;
  std::vector<std::string> values(std::string_view option) const;
  // The option as an integer in [lo, hi]; an error names the option and the value.
  Result<std::optional<long long>> integer(std::string_view option, long long lo, long long hi) const;

 private:
  std::vector<std::string> positionals_;
  std::set<std::string> flags_;
  std::multimap<std::string, std::string> options_;
  std::vector<std::pair<std::string, std::string>> ordered_;
};

}  // namespace signcom::tool
