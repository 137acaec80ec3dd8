// libFuzzer target: C3D bytes through signcom::import::read_c3d. Nothing may crash.
// Seeds: tests/data/c3d/*.c3d.

#include <cstddef>
#include <cstdint>
#include <span>

#include "signcom/import/c3d.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  (void)signcom::import::read_c3d(bytes, "fuzz.c3d");
  return 0;
}
