#include "signcom/core/error.h"

namespace signcom {

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::io:
      return "io";
    case ErrorCode::syntax:
      return "syntax";
    case ErrorCode::truncated:
      return "truncated";
    case ErrorCode::bad_value:
      return "bad_value";
    case ErrorCode::unsupported:
      return "unsupported";
    case ErrorCode::bad_magic:
      return "bad_magic";
    case ErrorCode::bad_version:
      return "bad_version";
    case ErrorCode::checksum:
      return "checksum";
    case ErrorCode::out_of_bounds:
      return "out_of_bounds";
    case ErrorCode::not_found:
      return "not_found";
    case ErrorCode::mismatch:
      return "mismatch";
    case ErrorCode::decode:
      return "decode";
  }
  return "unknown";
}

std::string Error::to_string() const {
  if (where.empty()) return message;
  return where + ": " + message;
}

}  // namespace signcom
