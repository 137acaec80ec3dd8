// libFuzzer target: the semantic-index blob of a pack through signcom::index::GlossIndex::parse, then
// the queries over what parsed (names, fields, OR and AND of the first glosses). Nothing may crash.
// Seeds: seeds/gloss_index (the golden pack's blob).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "signcom/index/gloss_index.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace signcom::index;
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  auto index = GlossIndex::parse(bytes);
  if (!index) return 0;
  (void)index->find("AMI");
  (void)index->list_glosses();
  for (std::uint16_t t = 0; t < index->tier_count() && t < 64; ++t) (void)index->tier_name(t);
  const auto n = static_cast<std::uint32_t>(index->gloss_count() < 64 ? index->gloss_count() : 64);
  for (std::uint32_t g = 0; g < n; ++g) {
    const std::string_view name = index->gloss_name(g);
    (void)index->find_gloss(name);
    for (const MotionId& m : index->motions_of(g)) {
      for (std::uint32_t k = 0; k < m.field_count && k < 16; ++k) (void)index->field(m, k);
      (void)index->field_value(m, "hand");
    }
  }
  if (n >= 2) {
    const std::array<std::string_view, 2> q = {index->gloss_name(0), index->gloss_name(n - 1)};
    std::array<MotionId, 16> out{};
    (void)index->query_any(q, PartFilter{}, out);
    (void)index->query_all(q, PartFilter{}, out);
  }
  return 0;
}
