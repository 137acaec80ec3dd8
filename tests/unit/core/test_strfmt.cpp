// signcom::strfmt (signcom/core/strfmt.h): placeholders, hex specs, 8-bit integers as numbers,
// shortest round-trip floats, and patterns with too few or too many placeholders.

#include "signcom/core/strfmt.h"

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

namespace {

TEST(Strfmt, ReplacesPlaceholdersInOrder) {
  EXPECT_EQ(signcom::strfmt("a {} b {} c", 1, std::string("x")), "a 1 b x c");
  EXPECT_EQ(signcom::strfmt("'{}'", "text"), "'text'");
  EXPECT_EQ(signcom::strfmt("no placeholders"), "no placeholders");
}

TEST(Strfmt, HexSpecs) {
  EXPECT_EQ(signcom::strfmt("{:x}", 255), "ff");
  EXPECT_EQ(signcom::strfmt("{:#x}", 4096u), "0x1000");
  EXPECT_EQ(signcom::strfmt("{:02x} {:02x}", std::uint8_t{0x53}, std::uint8_t{7}), "53 07");
  EXPECT_EQ(signcom::strfmt("0x{:016x}", std::uint64_t{0xabc}), "0x0000000000000abc");
  EXPECT_EQ(signcom::strfmt("{:x}", std::int8_t{-1}), "ff");
  // After a hex value the stream is back to decimal.
  EXPECT_EQ(signcom::strfmt("{:x} {}", 16, 16), "10 16");
  // On a non-integer the spec is ignored.
  EXPECT_EQ(signcom::strfmt("{:x}", std::string("s")), "s");
}

TEST(Strfmt, EightBitIntegersPrintAsNumbersCharAsCharacter) {
  EXPECT_EQ(signcom::strfmt("{} {}", std::int8_t{-3}, std::uint8_t{200}), "-3 200");
  EXPECT_EQ(signcom::strfmt("{}", 'A'), "A");
  EXPECT_EQ(signcom::strfmt("{}", true), "1");
}

TEST(Strfmt, FloatsPrintShortestRoundTrip) {
  EXPECT_EQ(signcom::strfmt("{}", 0.1), "0.1");
  EXPECT_EQ(signcom::strfmt("{}", 0.1f), "0.1");
  EXPECT_EQ(signcom::strfmt("{}", 1.5), "1.5");
  EXPECT_EQ(signcom::strfmt("{}", 100.0), "100");
  EXPECT_EQ(signcom::strfmt("{}", 0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(signcom::strfmt("{}", -2.0f), "-2");
}

TEST(Strfmt, MismatchedPlaceholdersAndArguments) {
  EXPECT_EQ(signcom::strfmt("{} and {}", 1), "1 and {}");
  EXPECT_EQ(signcom::strfmt("{}", 1, 2, 3), "1");
  EXPECT_EQ(signcom::strfmt("open { only", 1), "open { only");
}

}  // namespace
