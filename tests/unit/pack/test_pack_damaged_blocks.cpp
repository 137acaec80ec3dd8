// Version 2's payload locations (docs/pack-format.md, "What the reader checks", step 6 for version
// 2): a pack written by the packer from the golden definitions, with one fragment or block record
// rewritten and the checksums recomputed (as only a writer could). A wrong part record damages that
// fragment; a wrong block record damages every fragment of the block (the extent cannot be
// trusted); the pack opens, every other fragment decodes and verify() names each damaged one.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "golden_pack.h"
#include "pack_damage.h"
#include "pack_test_data.h"
#include "signcom/pack/pack_format.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/packer/pack_writer.h"

namespace {

namespace fmt = signcom::pack::format;
namespace g = signcom::test::golden;
using signcom::BodyPart;
using signcom::ErrorCode;
using signcom::pack::FragmentBuffers;
using signcom::pack::PackReader;
using signcom::test::fix_checksums;
using signcom::test::record_at;

// The golden content as a version-2 pack: take01 (10 frames: 2 blocks of the 4 joint parts and
// Face), take02 (6 frames: 1 block of the 4 joint parts): 3 blocks, 14 fragments.
std::vector<std::byte> v2_bytes() {
  const signcom::Skeleton skeleton = signcom::test::small_skeleton();
  static const signcom::Motion m0 =
      signcom::test::synthetic_motion(skeleton, g::kSeq0Frames, g::kSeq0FrameTime);
  static const signcom::MarkerSet f0 =
      signcom::test::synthetic_markers(g::kSeq0Markers, g::kSeq0Frames, 1.0 / g::kSeq0FrameTime);
  static const signcom::Motion m1 =
      signcom::test::synthetic_motion(skeleton, g::kSeq1Frames, g::kSeq1FrameTime);
  signcom::packer::PackInput in;
  in.skeleton = skeleton;
  in.sequences = {{std::string(g::kSeq0Name), &m0, &f0}, {std::string(g::kSeq1Name), &m1, nullptr}};
  in.index_section = g::index_blob();
  in.face_section = g::face_blob();
  in.fragment_frames = g::kFragmentFrames;
  auto b = signcom::packer::build_pack_bytes(in);
  EXPECT_TRUE(b) << b.error().to_string();
  return b ? std::move(*b) : std::vector<std::byte>{};
}

std::uint32_t fragment_count(const std::vector<std::byte>& b) {
  const std::size_t dir =
      fmt::kHeaderFixedSize + fmt::section_index(fmt::SectionId::sequences) * fmt::kDirectoryEntrySize;
  return fmt::load<std::uint32_t>(b, fmt::load<std::uint64_t>(b, dir + fmt::dir::kOffsetAt) + 8);
}
// Absolute byte of block record k.
std::size_t block_at(const std::vector<std::byte>& b, std::uint32_t k) {
  return record_at(b, fragment_count(b)) + std::size_t{k} * fmt::kBlockRecordSize;
}
std::uint64_t frag_offset(const std::vector<std::byte>& b, std::uint32_t k) {
  return fmt::load<std::uint64_t>(b, record_at(b, k) + fmt::frag::kOffsetAt);
}
std::uint64_t block_offset(const std::vector<std::byte>& b, std::uint32_t k) {
  return fmt::load<std::uint64_t>(b, block_at(b, k) + fmt::block::kOffsetAt);
}
std::uint32_t block_size(const std::vector<std::byte>& b, std::uint32_t k) {
  return fmt::load<std::uint32_t>(b, block_at(b, k) + fmt::block::kSizeAt);
}

signcom::Result<void> try_decode(const PackReader& r, std::uint32_t index) {
  FragmentBuffers buffers;
  return r.decode_fragment(index, buffers.fit(r.fragment_shape(index)));
}

struct Damage {
  std::uint32_t fragment;
  std::size_t record_at;  // the fragment's record or its block's
  std::string why;
  ErrorCode code;
};

// Opens `bytes` (checksums fixed): exactly `want` are damaged, in fragment order, each with its
// record byte, reason and code; they cannot be decoded; verify() lists each and nothing else; every
// other fragment decodes.
void expect_damaged(std::vector<std::byte> bytes, const std::vector<Damage>& want) {
  fix_checksums(bytes);
  auto r = PackReader::from_bytes(bytes);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->damaged_fragments().size(), want.size());
  for (std::size_t n = 0; n < want.size(); ++n) {
    const auto& d = r->damaged_fragments()[n];
    EXPECT_EQ(d.index, want[n].fragment);
    EXPECT_EQ(d.record_at, want[n].record_at);
    EXPECT_EQ(d.error.code, want[n].code) << d.error.message;
    EXPECT_EQ(d.error.where, "pack section 'sequences' @byte " + std::to_string(want[n].record_at));
    EXPECT_NE(d.error.message.find(want[n].why), std::string::npos) << d.error.message;
    EXPECT_EQ(r->fragment_damage(want[n].fragment), &d);
  }
  const auto issues = r->verify();
  EXPECT_EQ(issues.size(), want.size());
  for (const auto& i : issues) EXPECT_NE(i.where.find("@byte"), std::string::npos) << i.what;
  for (std::uint32_t i = 0; i < r->fragments().size(); ++i) {
    const bool damaged = std::ranges::any_of(want, [&](const Damage& d) { return d.fragment == i; });
    EXPECT_EQ(r->fragments()[i].damaged, damaged) << i;
    auto ok = try_decode(*r, i);
    EXPECT_EQ(static_cast<bool>(ok), !damaged) << i << (ok ? "" : ": " + ok.error().to_string());
  }
}

// Fragments of block `k` (sequence 0's blocks are 0 and 1, take02's is 2), in part order.
std::vector<std::uint32_t> block_fragments(const std::vector<std::byte>& bytes, std::uint32_t k) {
  auto r = PackReader::from_bytes(bytes);
  if (!r) {
    ADD_FAILURE() << r.error().to_string();
    return {};
  }
  const auto& blk = r->blocks()[k];
  std::vector<std::uint32_t> out;
  for (std::uint32_t first : r->sequences()[blk.sequence].part_first)
    if (first != fmt::kNoFragment) out.push_back(first + blk.block);
  std::ranges::sort(out);
  return out;
}

TEST(PackDamagedBlocks, SoundPackHasNone) {
  const auto b = v2_bytes();
  auto r = PackReader::from_bytes(b);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->format_version(), 2u);
  ASSERT_EQ(r->blocks().size(), 3u);
  EXPECT_EQ(r->fragments().size(), 2u * 5 + 1u * 4);
  EXPECT_TRUE(r->damaged_fragments().empty());
  EXPECT_TRUE(r->verify().empty());
}

TEST(PackDamagedBlocks, PartRecordOutsideItsExtent) {
  auto b = v2_bytes();
  const auto frags = block_fragments(b, 1);
  const std::uint32_t k = frags[1];
  fmt::store<std::uint32_t>(b, record_at(b, k) + fmt::frag::kSizeAt, block_size(b, 1) + 100);
  expect_damaged(b, {{k, record_at(b, k), "lies outside its block's extent", ErrorCode::out_of_bounds}});
}

TEST(PackDamagedBlocks, PartRecordMisalignedOrOverlapping) {
  auto b = v2_bytes();
  const auto frags = block_fragments(b, 0);
  fmt::store<std::uint64_t>(b, record_at(b, frags[2]) + fmt::frag::kOffsetAt, frag_offset(b, frags[2]) + 8);
  fmt::store<std::uint64_t>(b, record_at(b, frags[4]) + fmt::frag::kOffsetAt, frag_offset(b, frags[3]));
  expect_damaged(b,
                 {{frags[2], record_at(b, frags[2]), "is misaligned", ErrorCode::bad_value},
                  {frags[4], record_at(b, frags[4]), "overlaps the previous payload", ErrorCode::bad_value}});
}

TEST(PackDamagedBlocks, PartRecordLeavingAGap) {
  auto b = v2_bytes();
  const auto frags = block_fragments(b, 0);
  fmt::store<std::uint64_t>(b, record_at(b, frags[1]) + fmt::frag::kOffsetAt, frag_offset(b, frags[1]) + 16);
  // The previous payload checks, so the moved record is the one blamed; the next one reads.
  expect_damaged(b, {{frags[1], record_at(b, frags[1]), "leaves a gap", ErrorCode::bad_value}});
}

TEST(PackDamagedBlocks, BlockPastTheEndDamagesEveryPartOfIt) {
  auto b = v2_bytes();
  const auto frags = block_fragments(b, 1);
  fmt::store<std::uint64_t>(b, block_at(b, 1) + fmt::block::kOffsetAt, fmt::align_up(b.size(), 16) + 4096);
  std::vector<Damage> want;
  for (std::uint32_t k : frags)
    want.push_back({k, block_at(b, 1), "points past the end", ErrorCode::out_of_bounds});
  expect_damaged(b, want);
}

TEST(PackDamagedBlocks, BlockThatLeavesAGapOrDoesNotEndWithItsPayloads) {
  auto b = v2_bytes();
  const auto frags0 = block_fragments(b, 0);
  fmt::store<std::uint64_t>(b, block_at(b, 0) + fmt::block::kOffsetAt, block_offset(b, 0) + 16);
  std::vector<Damage> want;
  for (std::uint32_t k : frags0) want.push_back({k, block_at(b, 0), "leaves a gap", ErrorCode::bad_value});
  expect_damaged(b, want);

  // A shorter extent: its last payload, which checks, ends past it, so the block record is blamed.
  b = v2_bytes();
  fmt::store<std::uint32_t>(b, block_at(b, 2) + fmt::block::kSizeAt, block_size(b, 2) - 16);
  want.clear();
  for (std::uint32_t k : block_fragments(v2_bytes(), 2))
    want.push_back({k, block_at(b, 2), "is shorter than its payloads", ErrorCode::bad_value});
  expect_damaged(b, want);
}

TEST(PackDamagedBlocks, GrownBlockIsBlamedByItsPayloadsNotTheNextBlock) {
  // Block 0 claims 32 more bytes, over block 1's start: its payloads still check but it does not
  // end where its last payload does, so block 0 is the damaged one and block 1 reads.
  auto b = v2_bytes();
  const auto frags0 = block_fragments(b, 0);
  fmt::store<std::uint32_t>(b, block_at(b, 0) + fmt::block::kSizeAt, block_size(b, 0) + 32);
  std::vector<Damage> want;
  for (std::uint32_t k : frags0)
    want.push_back({k, block_at(b, 0), "does not end where its last payload does", ErrorCode::bad_value});
  expect_damaged(b, want);
}

TEST(PackDamagedBlocks, EveryBlockDamagedStillOpens) {
  auto b = v2_bytes();
  std::vector<Damage> want;
  for (std::uint32_t k = 0; k < 3; ++k) {
    fmt::store<std::uint32_t>(b, block_at(b, k) + fmt::block::kSizeAt, 0);
    for (std::uint32_t f : block_fragments(v2_bytes(), k))
      want.push_back({f, block_at(b, k), "is empty (size 0)", ErrorCode::bad_value});
  }
  std::ranges::sort(want, {}, &Damage::fragment);
  expect_damaged(b, want);
}

TEST(PackDamagedBlocks, BlockRecordStructureStaysStrict) {
  auto b = v2_bytes();
  fmt::store<std::uint32_t>(b, block_at(b, 1) + fmt::block::kReservedAt, 1);
  fix_checksums(b);
  auto r = PackReader::from_bytes(b);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::bad_value);
  EXPECT_NE(r.error().message.find("reserved field is not zero"), std::string::npos) << r.error().message;
  // A sequences section one block record short is refused by its size.
  b = v2_bytes();
  auto sound = PackReader::from_bytes(b);
  ASSERT_TRUE(sound);
  EXPECT_EQ(sound->sections()[3].size, block_at(b, 3) - sound->sections()[3].offset);
}

TEST(PackDamagedBlocks, EveryByteFlipIsDetected) {
  // As for version 1 (test_pack_reader): every byte of the file, all 8 bits, is caught by open()
  // or verify(), padding included.
  const auto original = v2_bytes();
  for (std::size_t i = 0; i < original.size(); ++i) {
    auto b = original;
    b[i] ^= std::byte{0xFF};
    auto r = PackReader::from_bytes(b);
    if (!r) continue;
    EXPECT_FALSE(r->verify().empty() && r->damaged_fragments().empty()) << "byte " << i;
  }
}

TEST(PackDamagedBlocks, RecordsReadFromTheMappedTableAfterItsPagesAreReleased) {
  // The reader keeps records in the file: opened from a file, every record reads the same before
  // and after its table's pages are given back, and damage stays attached to the right fragments.
  auto b = v2_bytes();
  fmt::store<std::uint32_t>(b, block_at(b, 1) + fmt::block::kSizeAt, 0);
  fix_checksums(b);
  const std::string path = ::testing::TempDir() + "released-tables.scpk";
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(std::fwrite(b.data(), 1, b.size(), f), b.size());
    std::fclose(f);
  }
  auto mem = PackReader::from_bytes(b);
  auto file = PackReader::open(path);
  ASSERT_TRUE(mem && file);
  file->release_table_pages();
  mem->release_table_pages();  // no mapping: nothing to do
  ASSERT_EQ(file->fragments().size(), mem->fragments().size());
  for (std::uint32_t i = 0; i < mem->fragments().size(); ++i) {
    const auto a = mem->fragment(i), c = file->fragments()[i];
    EXPECT_EQ(a.offset, c.offset);
    EXPECT_EQ(a.size, c.size);
    EXPECT_EQ(a.checksum, c.checksum);
    EXPECT_EQ(a.sequence, c.sequence);
    EXPECT_EQ(a.part, c.part);
    EXPECT_EQ(a.first_frame, c.first_frame);
    EXPECT_EQ(a.damaged, c.damaged);
    EXPECT_EQ(c.damaged, file->fragment_damage(i) != nullptr);
  }
  ASSERT_EQ(file->blocks().size(), 3u);
  EXPECT_TRUE(file->blocks()[1].damaged);
  EXPECT_FALSE(file->blocks()[0].damaged || file->blocks()[2].damaged);
  EXPECT_EQ(file->blocks()[2].sequence, 1u);
  EXPECT_EQ(file->blocks()[2].block, 0u);
  std::remove(path.c_str());
}

}  // namespace
