#pragma once
// How subcommands print errors: one line on stderr, "signcom-dbtool: <where>: <message>".

#include <cstdio>
#include <string_view>

#include "signcom/core/error.h"

namespace signcom::tool {

inline void print_error(const Error& e) {
  std::fprintf(stderr, "signcom-dbtool: %s\n", e.to_string().c_str());
}

inline int usage_error(std::string_view command, std::string_view usage) {
  std::fprintf(stderr, "usage: signcom-dbtool %.*s %.*s\n", static_cast<int>(command.size()), command.data(),
               static_cast<int>(usage.size()), usage.data());
  return 2;
}

}  // namespace signcom::tool
