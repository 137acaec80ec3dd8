// Codec version 2 stays readable bit for bit: every fragment of the committed golden pack
// (tests/data/pack/golden-v1.scpk, codec version 2 payloads) decodes to the same floats as when
// its digest was frozen. The digest is FNV-1a 64 over the decoded rotations, translations, markers
// and validity of every fragment in record order.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "signcom/pack/fragment_codec.h"
#include "signcom/pack/pack_reader.h"

namespace {

constexpr std::uint64_t kGoldenDecodedDigest = 0xbf9d9b6cd1c81acfull;

void fnv(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
}

TEST(FragmentCodecGolden, Version2PayloadsDecodeBitIdentically) {
  auto pack = signcom::pack::PackReader::open(SIGNCOM_TEST_DATA "/pack/golden-v1.scpk");
  ASSERT_TRUE(pack) << pack.error().to_string();
  std::uint64_t h = 0xcbf29ce484222325ull;
  signcom::pack::FragmentBuffers buffers;
  std::size_t version2 = 0;
  for (std::uint32_t i = 0; i < pack->fragments().size(); ++i) {
    auto payload = pack->fragment_payload(i);
    ASSERT_TRUE(payload) << payload.error().to_string();
    if (payload->size() > 4 && std::to_integer<int>((*payload)[4]) == 2) ++version2;
    const signcom::pack::FragmentView view = buffers.fit(pack->fragment_shape(i));
    auto ok = signcom::pack::decode_fragment(*payload, view);
    ASSERT_TRUE(ok) << ok.error().to_string();
    fnv(h, view.rotations.data(), view.rotations.size_bytes());
    fnv(h, view.translations.data(), view.translations.size_bytes());
    fnv(h, view.markers.data(), view.markers.size_bytes());
    fnv(h, view.marker_valid.data(), view.marker_valid.size_bytes());
  }
  EXPECT_EQ(version2, pack->fragments().size());
  EXPECT_EQ(h, kGoldenDecodedDigest) << std::hex << "digest 0x" << h;
}

}  // namespace
