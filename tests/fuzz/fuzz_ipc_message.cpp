// libFuzzer harness for the socket's message parser (clang only, not in the default build):
//   cmake -DCMAKE_CXX_COMPILER=clang++ ... && cmake --build . --target fuzz_ipc_message
//   ./fuzz_ipc_message -max_len=70000
// Each input is one request line. The parse must never crash, and every reply the server would
// write for it must be one line of valid JSON.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "signcom/ipc/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace signcom::ipc;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  auto request = parse_request(line, ParseLimits{}, 1);
  std::string out;
  if (!request) {
    append_error_reply(out, request.error().request_id, request.error().error);
  } else {
    append_success_reply(out, request->request_id, "null");
  }
  // One line: the only newline is the last byte.
  if (out.empty() || out.back() != '\n' || out.find('\n') != out.size() - 1) std::abort();
  return 0;
}
