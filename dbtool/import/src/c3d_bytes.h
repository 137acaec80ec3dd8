#pragma once
// Private to the C3D reader: bounds-aware decoding of 8-, 16- and 32-bit fields in the byte order and
// floating-point format of a C3D processor type (Intel: little-endian IEEE; DEC: little-endian 16-bit
// words, VAX F floating point; SGI/MIPS: big-endian IEEE).

#include <bit>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "signcom/import/c3d.h"

namespace signcom::import::c3d_detail {

// Converts the 32 bits of a VAX F float to a float. `bits` holds the first 16-bit word of the value
// (sign, 8-bit exponent with bias 128, high fraction) in its upper half and the second word (low
// fraction) in its lower half. The value is 0.1fff (binary, hidden bit) times 2^(exponent - 128):
// the IEEE reading of the same bits divided by 4, computed here without overflow for exponent 255.
// Exponent 0 with sign 0 is zero whatever the fraction; exponent 0 with sign 1 is the "reserved
// operand", returned as a quiet NaN.
inline float vax_f_to_float(std::uint32_t bits) {
  const std::uint32_t exponent = (bits >> 23) & 0xffu;
  const bool negative = (bits >> 31) != 0;
  if (exponent == 0) return negative ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
  const std::uint32_t mantissa = 0x800000u | (bits & 0x7fffffu);
  const double magnitude = std::ldexp(static_cast<double>(mantissa), static_cast<int>(exponent) - 152);
  const auto value = static_cast<float>(magnitude);
  return negative ? -value : value;
}

// A read-only view of the whole file that decodes fields at absolute byte offsets. Every accessor
// requires has(offset, size) to hold; callers check before reading (asserted in debug builds).
class C3dBytes {
 public:
  C3dBytes(std::span<const std::byte> bytes, C3dProcessor processor) : bytes_(bytes), processor_(processor) {}

  std::size_t size() const { return bytes_.size(); }
  C3dProcessor processor() const { return processor_; }
  void set_processor(C3dProcessor p) { processor_ = p; }

  // True when [offset, offset + count) lies inside the file (no overflow).
  bool has(std::size_t offset, std::size_t count) const {
    return offset <= bytes_.size() && count <= bytes_.size() - offset;
  }

  std::uint8_t u8(std::size_t offset) const {
    assert(offset < bytes_.size());
    return std::to_integer<std::uint8_t>(bytes_[offset]);
  }
  std::int8_t i8(std::size_t offset) const { return static_cast<std::int8_t>(u8(offset)); }

  std::uint16_t u16(std::size_t offset) const {
    const std::uint32_t a = u8(offset), b = u8(offset + 1);
    return static_cast<std::uint16_t>(processor_ == C3dProcessor::mips ? (a << 8) | b : (b << 8) | a);
  }
  std::int16_t i16(std::size_t offset) const { return static_cast<std::int16_t>(u16(offset)); }

  float f32(std::size_t offset) const {
    if (processor_ == C3dProcessor::dec) {
      const std::uint32_t high = u16(offset), low = u16(offset + 2);
      return vax_f_to_float((high << 16) | low);
    }
    const std::uint32_t b0 = u8(offset), b1 = u8(offset + 1), b2 = u8(offset + 2), b3 = u8(offset + 3);
    const std::uint32_t bits = processor_ == C3dProcessor::mips ? (b0 << 24) | (b1 << 16) | (b2 << 8) | b3
                                                                : (b3 << 24) | (b2 << 16) | (b1 << 8) | b0;
    return std::bit_cast<float>(bits);
  }

 private:
  std::span<const std::byte> bytes_;
  C3dProcessor processor_;
};

}  // namespace signcom::import::c3d_detail
