// libFuzzer target: BVH text through signcom::import::read_bvh, both with and without truncation
// allowed (first byte chooses). Nothing may crash. Seeds: tests/data/bvh, tests/data/corpus/*.bvh.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "signcom/import/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  signcom::import::BvhReadOptions options;
  options.allow_truncated = size == 0 || (data[0] & 1) == 0;
  (void)signcom::import::read_bvh(text, "fuzz.bvh", options);
  return 0;
}
