// libFuzzer target: the scenario script (docs/script.md) through signcom::anim::parse_script, against
// the synthetic signer's skeleton and a fixed lookup (three instances of any gloss).
// Nothing may crash. Seeds: seeds/script (and assets/stories/*.scn); dictionary: dict/script.dict.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "signcom/anim/script.h"
#include "signcom/synth/skeleton.h"

namespace {

// Every gloss has three instances, with a range derived from its spelling, except the glosses
// starting with 'X' (unknown). Odd lengths drive the hands, even lengths leave parts to the script.
std::optional<signcom::anim::MotionRef> lookup(std::string_view gloss, std::uint32_t instance) {
  using namespace signcom;
  if (instance >= 3 || (!gloss.empty() && gloss.front() == 'X')) return std::nullopt;
  const auto n = static_cast<std::uint32_t>(gloss.size());
  const PartMask hands = part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers) |
                         part_bit(BodyPart::LeftUpper) | part_bit(BodyPart::LeftFingers);
  return anim::MotionRef{n % 4, 10 * instance, 10 * instance + 1 + 7 * n, n % 3 == 0 ? 120.0 : 100.0,
                         n % 2 == 1 ? hands : PartMask{0}};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const signcom::Skeleton skeleton = signcom::synth::make_signer_skeleton();
  static const signcom::anim::ScriptOptions options = [] {
    signcom::anim::ScriptOptions o;
    o.name = "fuzz.scn";
    o.lookup = lookup;
    return o;
  }();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)signcom::anim::parse_script(text, skeleton, options);
  return 0;
}
