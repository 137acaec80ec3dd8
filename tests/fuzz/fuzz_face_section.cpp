// libFuzzer target: the face section of a pack through signcom::face::parse_face_section; a blob that
// parses must also pass validate_face_model. Nothing may crash. Seeds: seeds/face_section.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "signcom/face/face_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  auto model = signcom::face::parse_face_section(bytes);
  if (model && !signcom::face::validate_face_model(*model)) std::abort();
  return 0;
}
