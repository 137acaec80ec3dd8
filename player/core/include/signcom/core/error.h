#pragma once
// Typed errors for everything that comes from outside (files, sockets, devices, scripts).
// Programming errors are assertions, never an Error.

#include <cstdint>
#include <expected>
#include <string>
#include <string_view>

namespace signcom {

// What went wrong, as an enumerated item: tests assert on the code, not on the message text.
enum class ErrorCode : std::uint8_t {
  io,             // the operating system refused a read, write, open, rename or fsync
  syntax,         // text input does not follow its grammar
  truncated,      // input ends before what its header or grammar announced
  bad_value,      // a field holds a value outside its allowed range
  unsupported,    // well-formed input using a feature this project does not handle
  bad_magic,      // a binary file does not start with the expected magic
  bad_version,    // a known format with an unknown version
  checksum,       // stored and computed checksums differ
  out_of_bounds,  // an offset or size points outside its container
  not_found,      // a named thing (gloss, joint, tier, file) does not exist
  mismatch,       // two inputs that must agree do not (skeletons, frame counts)
  decode,         // a codec refused its payload
};

std::string_view to_string(ErrorCode code);

// `where` locates the problem: "file.bvh:12:5", "file.c3d@byte 512", "pack section 'index'",
// "corpus.toml:7". `message` says what was found and what was expected.
struct Error {
  ErrorCode code = ErrorCode::io;
  std::string where;
  std::string message;

  // "where: message" (or just the message when `where` is empty).
  std::string to_string() const;
};

template <class T>
using Result = std::expected<T, Error>;

// Shorthand for `return fail(...)` inside functions returning Result<T>.
inline std::unexpected<Error> fail(ErrorCode code, std::string where, std::string message) {
  return std::unexpected<Error>(Error{code, std::move(where), std::move(message)});
}

}  // namespace signcom
