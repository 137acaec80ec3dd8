// format's record layouts against docs/pack-format.md: every field of one record of each kind in the
// golden packs, read once through the layout table and once by the offsets and types the page's
// tables give, written out here as plain numbers and decoded byte by byte (not with format::load).

#include <gtest/gtest.h>

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "golden_pack.h"
#include "signcom/pack/pack_format.h"

namespace {

namespace fmt = signcom::pack::format;
namespace g = signcom::test::golden;
using Bytes = std::vector<std::byte>;

Bytes read_file(const char* path) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<char> c((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  Bytes b(c.size());
  std::memcpy(b.data(), c.data(), c.size());
  return b;
}

// Little-endian, as the page's "Conventions" state, one byte at a time.
std::uint64_t le(const Bytes& b, std::size_t at, std::size_t width) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < width; ++i)
    v |= std::uint64_t{std::to_integer<std::uint8_t>(b.at(at + i))} << (8 * i);
  return v;
}
std::uint8_t u8(const Bytes& b, std::size_t at) {
  return static_cast<std::uint8_t>(le(b, at, 1));
}
std::uint16_t u16(const Bytes& b, std::size_t at) {
  return static_cast<std::uint16_t>(le(b, at, 2));
}
std::int16_t i16(const Bytes& b, std::size_t at) {
  return static_cast<std::int16_t>(u16(b, at));
}
std::uint32_t u32(const Bytes& b, std::size_t at) {
  return static_cast<std::uint32_t>(le(b, at, 4));
}
std::uint64_t u64(const Bytes& b, std::size_t at) {
  return le(b, at, 8);
}
float f32(const Bytes& b, std::size_t at) {
  return std::bit_cast<float>(u32(b, at));
}
double f64(const Bytes& b, std::size_t at) {
  return std::bit_cast<double>(u64(b, at));
}

// Field `f` of the record at `record`, through the table.
template <class T, std::size_t N>
T table(const Bytes& b, std::size_t record, fmt::Field<T, N> f, std::size_t i = 0) {
  return fmt::get(std::span<const std::byte>(b), record, f, i);
}

// One golden pack and where the page puts its sections and tables.
struct Pack {
  Bytes b;
  std::uint64_t section_at[7] = {};  // by section id 1-6, from the directory at 48 + 32 (id - 1)
  std::uint32_t S = 0, F = 0, L = 0, J = 0, E = 0;
  std::uint64_t seqs = 0, labels = 0, frags = 0, blocks = 0;  // absolute bytes of the tables
  explicit Pack(const char* path) : b(read_file(path)) {
    for (std::uint32_t id = 1; id <= 6; ++id) section_at[id] = u64(b, 48 + 32 * (id - 1) + 8);
    J = u32(b, section_at[2] + 0);
    E = u32(b, section_at[2] + 4);
    seqs = section_at[4];
    S = u32(b, seqs + 0);
    F = u32(b, seqs + 8);
    L = u32(b, seqs + 12);
    labels = seqs + 16 + 64 * std::uint64_t{S};
    frags = labels + 8 * std::uint64_t{L};
    blocks = frags + 32 * std::uint64_t{F};
  }
};

class PackLayout : public ::testing::TestWithParam<int> {
 protected:
  Pack p{GetParam() == 1 ? SIGNCOM_TEST_DATA "/pack/golden-v1.scpk"
                         : SIGNCOM_TEST_DATA "/pack/golden-v2.scpk"};
};

TEST_P(PackLayout, Header) {
  using H = fmt::HeaderLayout;
  const Bytes& b = p.b;
  ASSERT_GE(b.size(), 240u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(table(b, 0, H::magic, i), static_cast<char>(u8(b, i)));
  EXPECT_EQ(table(b, 0, H::version), u32(b, 4));
  EXPECT_EQ(table(b, 0, H::version), static_cast<std::uint32_t>(GetParam()));
  EXPECT_EQ(table(b, 0, H::page_size), u32(b, 8));
  EXPECT_EQ(table(b, 0, H::flags), u32(b, 12));
  EXPECT_EQ(table(b, 0, H::file_size), u64(b, 16));
  EXPECT_EQ(table(b, 0, H::file_size), b.size());
  EXPECT_EQ(table(b, 0, H::section_count), u32(b, 24));
  EXPECT_EQ(table(b, 0, H::reserved0), u32(b, 28));
  EXPECT_EQ(table(b, 0, H::checksum), u64(b, 32));
  EXPECT_EQ(table(b, 0, H::reserved1), u64(b, 40));
}

TEST_P(PackLayout, DirectoryEntries) {
  using D = fmt::DirectoryEntryLayout;
  const Bytes& b = p.b;
  for (const fmt::SectionId id : fmt::kSectionOrder) {
    const std::size_t at = fmt::directory_entry_at(id);
    const std::size_t literal = 48 + 32 * (static_cast<std::size_t>(id) - 1);
    ASSERT_EQ(at, literal);
    EXPECT_EQ(table(b, at, D::id), u32(b, literal + 0));
    EXPECT_EQ(table(b, at, D::id), static_cast<std::uint32_t>(id));
    EXPECT_EQ(table(b, at, D::reserved), u32(b, literal + 4));
    EXPECT_EQ(table(b, at, D::offset), u64(b, literal + 8));
    EXPECT_EQ(table(b, at, D::size), u64(b, literal + 16));
    EXPECT_EQ(table(b, at, D::checksum), u64(b, literal + 24));
  }
  // The placement rule the writer and the reader share, against the page's.
  std::uint64_t end = 240;
  for (const fmt::SectionId id : fmt::kSectionOrder) {
    const std::uint64_t at = u64(b, fmt::directory_entry_at(id) + 8);
    const std::uint64_t align = id != fmt::SectionId::fragments ? 8 : GetParam() == 1 ? 4096 : 16;
    EXPECT_EQ(fmt::section_start(id, end, static_cast<std::uint32_t>(GetParam())),
              (end + align - 1) / align * align);
    EXPECT_EQ(at, fmt::section_start(id, end, static_cast<std::uint32_t>(GetParam())));
    end = at + u64(b, fmt::directory_entry_at(id) + 16);
  }
}

TEST_P(PackLayout, SkeletonRecords) {
  const Bytes& b = p.b;
  const std::uint64_t s = p.section_at[2];
  using H = fmt::SkeletonHeaderLayout;
  EXPECT_EQ(table(b, s, H::joint_count), u32(b, s + 0));
  EXPECT_EQ(table(b, s, H::end_site_count), u32(b, s + 4));
  const fmt::StringRef unit = table(b, s, H::unit);
  EXPECT_EQ(unit.offset, u32(b, s + 8));
  EXPECT_EQ(unit.length, u32(b, s + 12));
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(b.data() + p.section_at[1] + unit.offset), unit.length),
            g::kUnit);
  const fmt::SkeletonLayout layout{p.J, p.E};
  EXPECT_EQ(layout.size(), 16 + 24 * std::uint64_t{p.J} + 16 * std::uint64_t{p.E});
  EXPECT_EQ(layout.size(), u64(b, 48 + 32 * 1 + 16));
  ASSERT_GE(p.J, 2u);
  ASSERT_GE(p.E, 1u);
  using R = fmt::JointRecordLayout;
  for (const std::uint32_t j : {0u, p.J - 1}) {
    const std::uint64_t at = s + 16 + 24 * std::uint64_t{j};
    ASSERT_EQ(s + layout.joint_at(j), at);
    EXPECT_EQ(table(b, at, R::name).offset, u32(b, at + 0));
    EXPECT_EQ(table(b, at, R::name).length, u32(b, at + 4));
    EXPECT_EQ(table(b, at, R::parent), i16(b, at + 8));
    EXPECT_EQ(table(b, at, R::part), u8(b, at + 10));
    EXPECT_EQ(table(b, at, R::flags), u8(b, at + 11));
    for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(table(b, at, R::bind_offset, c), f32(b, at + 12 + 4 * c));
  }
  EXPECT_EQ(table(b, s + layout.joint_at(0), R::parent), -1);
  using E = fmt::EndSiteRecordLayout;
  for (const std::uint32_t e : {0u, p.E - 1}) {
    const std::uint64_t at = s + 16 + 24 * std::uint64_t{p.J} + 16 * std::uint64_t{e};
    ASSERT_EQ(s + layout.end_site_at(e), at);
    EXPECT_EQ(table(b, at, E::parent), i16(b, at + 0));
    EXPECT_EQ(table(b, at, E::reserved), u16(b, at + 2));
    for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(table(b, at, E::offset, c), f32(b, at + 4 + 4 * c));
  }
}

TEST_P(PackLayout, SequenceRecordsAndLabels) {
  const Bytes& b = p.b;
  using H = fmt::SequencesHeaderLayout;
  EXPECT_EQ(table(b, p.seqs, H::sequence_count), u32(b, p.seqs + 0));
  EXPECT_EQ(table(b, p.seqs, H::fragment_frames), u32(b, p.seqs + 4));
  EXPECT_EQ(table(b, p.seqs, H::fragment_frames), g::kFragmentFrames);
  EXPECT_EQ(table(b, p.seqs, H::fragment_count), u32(b, p.seqs + 8));
  EXPECT_EQ(table(b, p.seqs, H::marker_label_count), u32(b, p.seqs + 12));
  ASSERT_EQ(p.S, 2u);
  ASSERT_EQ(p.L, g::kSeq0Markers);
  using R = fmt::SequenceRecordLayout;
  std::uint64_t block_total = 0;
  for (std::uint32_t i = 0; i < p.S; ++i) {
    const std::uint64_t at = p.seqs + 16 + 64 * std::uint64_t{i};
    const fmt::StringRef name = table(b, at, R::name);
    EXPECT_EQ(name.offset, u32(b, at + 0));
    EXPECT_EQ(name.length, u32(b, at + 4));
    EXPECT_EQ(
        std::string(reinterpret_cast<const char*>(b.data() + p.section_at[1] + name.offset), name.length),
        i == 0 ? g::kSeq0Name : g::kSeq1Name);
    EXPECT_EQ(table(b, at, R::frame_count), u32(b, at + 8));
    EXPECT_EQ(table(b, at, R::marker_count), u32(b, at + 12));
    EXPECT_EQ(table(b, at, R::rate), f64(b, at + 16));
    EXPECT_EQ(table(b, at, R::marker_label_first), u32(b, at + 24));
    EXPECT_EQ(table(b, at, R::block_count), u32(b, at + 28));
    for (std::size_t part = 0; part < 8; ++part)
      EXPECT_EQ(table(b, at, R::part_first, part), u32(b, at + 32 + 4 * part));
    block_total += u32(b, at + 28);
  }
  EXPECT_EQ(table(b, p.seqs + 16, R::frame_count), g::kSeq0Frames);
  // The marker-label refs, then the section's size: 16 + 64 S + 8 L + 32 F + 16 T.
  for (std::uint32_t l = 0; l < p.L; ++l) {
    const std::uint64_t at = p.labels + 8 * std::uint64_t{l};
    EXPECT_EQ(table(b, at, fmt::StringRefLayout::offset), u32(b, at + 0));
    EXPECT_EQ(table(b, at, fmt::StringRefLayout::length), u32(b, at + 4));
  }
  const std::uint64_t T = GetParam() == 1 ? 0 : block_total;
  const fmt::SequencesLayout layout{p.S, p.L, p.F, T};
  EXPECT_EQ(p.seqs + layout.label_at(0), p.labels);
  EXPECT_EQ(p.seqs + layout.fragment_at(0), p.frags);
  EXPECT_EQ(p.seqs + layout.block_at(0), p.blocks);
  EXPECT_EQ(layout.size(),
            16 + 64 * std::uint64_t{p.S} + 8 * std::uint64_t{p.L} + 32 * std::uint64_t{p.F} + 16 * T);
  EXPECT_EQ(layout.size(), u64(b, 48 + 32 * 3 + 16));
}

TEST_P(PackLayout, FragmentRecords) {
  const Bytes& b = p.b;
  using R = fmt::FragmentRecordLayout;
  ASSERT_GE(p.F, 2u);
  for (const std::uint32_t k : {0u, 1u, p.F - 1}) {
    const std::uint64_t at = p.frags + 32 * std::uint64_t{k};
    EXPECT_EQ(table(b, at, R::offset), u64(b, at + 0));
    EXPECT_EQ(table(b, at, R::size), u32(b, at + 8));
    EXPECT_EQ(table(b, at, R::first_frame), u32(b, at + 12));
    EXPECT_EQ(table(b, at, R::frame_count), u32(b, at + 16));
    EXPECT_EQ(table(b, at, R::part), u8(b, at + 20));
    for (std::size_t r = 0; r < 3; ++r) EXPECT_EQ(table(b, at, R::reserved, r), u8(b, at + 21 + r));
    EXPECT_EQ(table(b, at, R::checksum), u64(b, at + 24));
    // Version 1: a page per payload; version 2: 16-byte aligned.
    EXPECT_EQ(u64(b, at + 0) % (GetParam() == 1 ? 4096 : 16), 0u);
  }
  EXPECT_EQ(table(b, p.frags, R::offset), p.section_at[6]);
}

TEST_P(PackLayout, BlockRecords) {
  const Bytes& b = p.b;
  if (GetParam() == 1) {
    EXPECT_EQ(p.blocks, p.section_at[4] + u64(b, 48 + 32 * 3 + 16));  // no block table
    return;
  }
  using R = fmt::BlockRecordLayout;
  const std::uint64_t count = (p.section_at[4] + u64(b, 48 + 32 * 3 + 16) - p.blocks) / 16;
  ASSERT_GE(count, 2u);
  for (const std::uint64_t k : {std::uint64_t{0}, count - 1}) {
    const std::uint64_t at = p.blocks + 16 * k;
    EXPECT_EQ(table(b, at, R::offset), u64(b, at + 0));
    EXPECT_EQ(table(b, at, R::size), u32(b, at + 8));
    EXPECT_EQ(table(b, at, R::reserved), u32(b, at + 12));
  }
  EXPECT_EQ(table(b, p.blocks, R::offset), p.section_at[6]);
}

INSTANTIATE_TEST_SUITE_P(Versions, PackLayout, ::testing::Values(1, 2),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return "v" + std::to_string(i.param);
                         });

// The tiling check itself: a gap, an overlap, a short or a long record are refused.
TEST(PackLayoutCheck, TilesRefusesGapsOverlapsAndWrongSizes) {
  constexpr fmt::FieldExtent sound[] = {{"a", 0, 4}, {"b", 4, 8}, {"c", 12, 4}};
  constexpr fmt::FieldExtent gap[] = {{"a", 0, 4}, {"b", 5, 8}};
  constexpr fmt::FieldExtent overlap[] = {{"a", 0, 4}, {"b", 3, 8}};
  constexpr fmt::FieldExtent late[] = {{"a", 1, 4}};
  static_assert(fmt::tiles(sound, 16));
  static_assert(!fmt::tiles(sound, 15) && !fmt::tiles(sound, 17));
  static_assert(!fmt::tiles(gap, 13) && !fmt::tiles(overlap, 11) && !fmt::tiles(late, 5));
  // Every record kind's extents, as docs/pack-format.md's tables list them.
  static_assert(fmt::FragmentRecordLayout::part.at == 20 && fmt::FragmentRecordLayout::reserved.width == 3);
  static_assert(fmt::SequenceRecordLayout::part_first.at == 32 &&
                fmt::SequenceRecordLayout::part_first.width == 32);
  static_assert(fmt::HeaderLayout::checksum.at == 32 && fmt::BlockRecordLayout::reserved.at == 12);
  SUCCEED();
}

}  // namespace
