#pragma once
// A JSON reader for untrusted lines: nlohmann's SAX parser (iterative, never recursive) feeding a
// DOM builder that stops at a depth cap and refuses duplicate keys. Never throws.

#include <cstddef>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace signcom::ipc::detail {

struct JsonReadError {
  std::size_t byte = 0;  // offset in the line where the reader stopped
  std::string message;
};

// Parses `text` into `out`. Returns false and fills `error` on any syntax error, invalid UTF-8,
// duplicate key, nesting deeper than max_depth, or when allocation fails.
bool read_json(std::string_view text, std::size_t max_depth, nlohmann::json& out, JsonReadError& error);

}  // namespace signcom::ipc::detail
