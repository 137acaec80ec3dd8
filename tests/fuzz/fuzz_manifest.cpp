// libFuzzer target: corpus.toml text through signcom::corpus::parse_manifest. Nothing may crash.
// Seeds: tests/data/corpus/corpus.toml, assets/corpus/corpus.toml; dictionary: dict/manifest.dict.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

#include "signcom/corpus/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  static const std::filesystem::path path = "/nonexistent/fuzz/corpus.toml";
  (void)signcom::corpus::parse_manifest(text, path);
  return 0;
}
