// libFuzzer target: ELAN .eaf XML through signcom::import::read_eaf. Nothing may crash.
// Seeds: tests/data/eaf, tests/data/corpus/*.eaf; dictionary: dict/eaf.dict.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "signcom/import/eaf.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view xml(reinterpret_cast<const char*>(data), size);
  (void)signcom::import::read_eaf(xml, "fuzz.eaf");
  return 0;
}
