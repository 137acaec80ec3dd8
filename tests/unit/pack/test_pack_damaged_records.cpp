// Fragment records whose payload location is wrong (docs/pack-format.md, "What the reader checks"): the
// golden pack with one or more records rewritten and the sequences section and header checksums recomputed
// (as only a writer could), so that the reader's record checks are what finds them. Open succeeds, the record
// is listed in damaged_fragments() with the record's byte and the reason, every read or decode of that
// fragment returns that error (never touching the bytes it points at), verify() names it, and every other
// fragment still decodes. Damage to a record's structure (part, frames) and to any checksummed byte still
// refuses the pack.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "pack_damage.h"
#include "signcom/pack/pack_format.h"
#include "signcom/pack/pack_reader.h"

namespace {

namespace fmt = signcom::pack::format;
using signcom::ErrorCode;
using signcom::pack::FragmentBuffers;
using signcom::pack::PackReader;
using signcom::test::fix_checksums;
using signcom::test::record_at;

std::vector<std::byte> golden_bytes() {
  std::ifstream f(SIGNCOM_TEST_DATA "/pack/golden-v1.scpk", std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(c.size());
  std::transform(c.begin(), c.end(), b.begin(), [](char x) { return static_cast<std::byte>(x); });
  return b;
}

std::uint64_t record_offset(const std::vector<std::byte>& b, std::uint32_t k) {
  return fmt::load<std::uint64_t>(b, record_at(b, k) + fmt::frag::kOffsetAt);
}
std::uint32_t record_size(const std::vector<std::byte>& b, std::uint32_t k) {
  return fmt::load<std::uint32_t>(b, record_at(b, k) + fmt::frag::kSizeAt);
}
void set_offset(std::vector<std::byte>& b, std::uint32_t k, std::uint64_t v) {
  fmt::store<std::uint64_t>(b, record_at(b, k) + fmt::frag::kOffsetAt, v);
}
void set_size(std::vector<std::byte>& b, std::uint32_t k, std::uint32_t v) {
  fmt::store<std::uint32_t>(b, record_at(b, k) + fmt::frag::kSizeAt, v);
}

// Decodes fragment `index` into freshly sized buffers.
signcom::Result<void> try_decode(const PackReader& r, std::uint32_t index) {
  FragmentBuffers buffers;
  return r.decode_fragment(index, buffers.fit(r.fragment_shape(index)));
}

// Opens `bytes` (checksums fixed) and checks that exactly the records `damaged` are listed, each
// with its record byte, `why` in the message and its code (one of `codes`, or `codes[0]` for all); that they
// cannot be read or decoded and verify() names each (and nothing else); and that every other fragment
// decodes.
void expect_damaged(std::vector<std::byte> bytes, const std::vector<std::uint32_t>& damaged,
                    const std::vector<std::string>& why, const std::vector<ErrorCode>& codes) {
  fix_checksums(bytes);
  auto r = PackReader::from_bytes(bytes);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->damaged_fragments().size(), damaged.size());
  for (std::size_t n = 0; n < damaged.size(); ++n) {
    const auto& d = r->damaged_fragments()[n];
    const std::uint32_t k = damaged[n];
    EXPECT_EQ(d.index, k);
    EXPECT_EQ(d.record_at, record_at(bytes, k));
    EXPECT_EQ(d.error.code, codes.size() == 1 ? codes[0] : codes[n]);
    EXPECT_EQ(d.error.where, "pack section 'sequences' @byte " + std::to_string(record_at(bytes, k)));
    EXPECT_NE(d.error.message.find(why[n]), std::string::npos) << d.error.message;
    EXPECT_EQ(d.error.message.rfind("fragment seq ", 0), 0u) << d.error.message;
    EXPECT_TRUE(r->fragments()[k].damaged);
    EXPECT_EQ(r->fragment_damage(k), &d);
  }
  std::vector<signcom::pack::VerifyIssue> issues = r->verify();
  ASSERT_EQ(issues.size(), damaged.size());
  for (std::uint32_t i = 0; i < r->fragments().size(); ++i) {
    const auto it = std::ranges::find(damaged, i);
    if (it == damaged.end()) {
      EXPECT_FALSE(r->fragments()[i].damaged) << i;
      EXPECT_EQ(r->fragment_damage(i), nullptr) << i;
      auto ok = try_decode(*r, i);
      EXPECT_TRUE(ok) << i << ": " << ok.error().to_string();
      continue;
    }
    const auto& d = *r->fragment_damage(i);
    auto ok = try_decode(*r, i);
    ASSERT_FALSE(ok) << i;
    EXPECT_EQ(ok.error().code, d.error.code);
    EXPECT_EQ(ok.error().where, d.error.where);
    EXPECT_EQ(ok.error().message, d.error.message);
    auto payload = r->fragment_payload(i);
    ASSERT_FALSE(payload);
    EXPECT_EQ(payload.error().where, d.error.where);
    // A payload read elsewhere (the streamer's pread) is refused too, whatever its bytes.
    const std::vector<std::byte> some(r->fragments()[i].size > 4096 ? 4096 : r->fragments()[i].size);
    EXPECT_FALSE(r->check_payload(i, some));
    const auto n = static_cast<std::size_t>(it - damaged.begin());
    EXPECT_EQ(issues[n].where, d.error.where);
    EXPECT_EQ(issues[n].what, d.error.message);
  }
  EXPECT_LE(r->max_fragment_shape().payload_bytes, 4096u);  // the bogus sizes are left out
}

TEST(PackDamagedRecords, GoldenPackHasNone) {
  const auto bytes = golden_bytes();  // from_bytes reads them for as long as the reader lives
  auto r = PackReader::from_bytes(bytes);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->damaged_fragments().empty());
  for (std::uint32_t i = 0; i < r->fragments().size(); ++i) EXPECT_EQ(r->fragment_damage(i), nullptr);
  EXPECT_EQ(r->fragment_damage(1000), nullptr);
}

TEST(PackDamagedRecords, SizePastTheEndOfTheFile) {
  auto b = golden_bytes();
  const std::uint32_t last = 13;
  const std::uint64_t off = record_offset(b, last);
  const std::uint32_t size = record_size(b, last) + 10 * 4096;
  set_size(b, last, size);
  expect_damaged(b, {last},
                 {"points past the end (offset " + std::to_string(off) + " + size " + std::to_string(size) +
                  " > file size " + std::to_string(b.size()) + ")"},
                 {ErrorCode::out_of_bounds});
}

TEST(PackDamagedRecords, OffsetPastTheEndWithoutOverflow) {
  auto b = golden_bytes();
  set_offset(b, 4, 0xFFFFFFFFFFFFF000u);  // offset + size wraps around in 64 bits
  set_offset(b, 7, b.size());
  set_size(b, 9, 0xFFFFFFFFu);
  expect_damaged(b, {4, 7, 9}, {"points past the end", "points past the end", "points past the end"},
                 {ErrorCode::out_of_bounds});
}

TEST(PackDamagedRecords, OffsetOverTheHeaderAndMetadata) {
  auto b = golden_bytes();
  set_offset(b, 0, 0);
  expect_damaged(b, {0}, {"points before the fragments section (offset 0, the section starts at byte 4096)"},
                 {ErrorCode::out_of_bounds});
}

TEST(PackDamagedRecords, Misaligned) {
  auto b = golden_bytes();
  set_offset(b, 5, record_offset(b, 5) + 8);
  expect_damaged(b, {5}, {"is misaligned (offset 24584 is not a multiple of the page size 4096)"},
                 {ErrorCode::bad_value});
}

TEST(PackDamagedRecords, OverlappingThePreviousPayload) {
  auto b = golden_bytes();
  set_offset(b, 3, record_offset(b, 2));
  expect_damaged(b, {3}, {"overlaps the previous payload (offset 12288"}, {ErrorCode::bad_value});
}

TEST(PackDamagedRecords, PointingAtTheNextPayloadLeavesAGap) {
  auto b = golden_bytes();
  set_offset(b, 6, record_offset(b, 7));
  // Fragment 6 now claims fragment 7's page; 7 itself is sound.
  expect_damaged(b, {6}, {"leaves a gap (payload at byte 32768, expected 28672)"}, {ErrorCode::bad_value});
}

TEST(PackDamagedRecords, SizeGrownIntoTheNextPayloadBlamesTheRightRecord) {
  // Record 8 overlaps record 9 now; 8's payload fails its checksum, so 8 is the damaged one.
  auto b = golden_bytes();
  set_size(b, 8, record_size(b, 8) + 4096);  // still inside the file
  expect_damaged(b, {8},
                 {"disagrees with the next record (payload [36864, +4256) ends, padded, at byte 45056"},
                 {ErrorCode::bad_value});
}

TEST(PackDamagedRecords, LastRecordThatDoesNotEndTheFile) {
  // Record 12 past the end; record 13 moved onto 12's page (allowed after a damaged record) does
  // not end the file and fails its checksum there.
  auto b = golden_bytes();
  const std::uint64_t twelve = record_offset(b, 12);
  set_offset(b, 12, b.size());
  set_offset(b, 13, twelve);
  expect_damaged(b, {12, 13}, {"points past the end", "does not end the file (payload [53248, +88)"},
                 {ErrorCode::out_of_bounds, ErrorCode::bad_value});
}

TEST(PackDamagedRecords, EmptyPayload) {
  auto b = golden_bytes();
  set_size(b, 10, 0);
  expect_damaged(b, {10}, {"has an empty payload (size 0)"}, {ErrorCode::bad_value});
}

TEST(PackDamagedRecords, EveryRecordDamagedStillOpens) {
  auto b = golden_bytes();
  std::vector<std::uint32_t> all;
  std::vector<std::string> why;
  for (std::uint32_t k = 0; k < 14; ++k) {
    set_offset(b, k, std::uint64_t{1} << 40);
    all.push_back(k);
    why.push_back("points past the end");
  }
  expect_damaged(b, all, why, {ErrorCode::out_of_bounds});
}

TEST(PackDamagedRecords, ADamagedRecordInAnUnfixedSectionIsStillRefused) {
  // Without recomputed checksums, the same edit fails the sequences section's checksum.
  auto b = golden_bytes();
  set_offset(b, 3, 0);
  auto r = PackReader::from_bytes(b);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::checksum);
  EXPECT_EQ(r.error().where, "pack section 'sequences'");
}

TEST(PackDamagedRecords, RecordStructureStaysStrict) {
  // A record's part and frames give the shapes readers size buffers from: still refused.
  auto b = golden_bytes();
  fmt::store<std::uint8_t>(b, record_at(b, 2) + fmt::frag::kPartAt, 4);
  fix_checksums(b);
  auto r = PackReader::from_bytes(b);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::bad_value);
  EXPECT_NE(r.error().message.find("record says part 4"), std::string::npos) << r.error().message;
  b = golden_bytes();
  fmt::store<std::uint32_t>(b, record_at(b, 1) + fmt::frag::kFrameCountAt, 9);
  fix_checksums(b);
  r = PackReader::from_bytes(b);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("frames [8, +9), expected [8, +2)"), std::string::npos)
      << r.error().message;
}

TEST(PackDamagedRecords, OpenedFromAFileTheWhereNamesTheFile) {
  auto b = golden_bytes();
  set_offset(b, 2, 0);
  fix_checksums(b);
  const std::string path = ::testing::TempDir() + "damaged-record.scpk";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  auto r = PackReader::open(path);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->damaged_fragments().size(), 1u);
  EXPECT_EQ(r->damaged_fragments()[0].error.to_string(),
            path +
                ": pack section 'sequences' @byte 720: fragment seq 0 'take01' part RightUpper #0 points "
                "before the fragments section (offset 0, the section starts at byte 4096)");
  // Moved readers keep the list.
  PackReader moved = std::move(*r);
  EXPECT_EQ(moved.damaged_fragments().size(), 1u);
  EXPECT_NE(moved.fragment_damage(2), nullptr);
}

}  // namespace
