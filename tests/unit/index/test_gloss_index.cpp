// GlossIndex: build -> serialise -> parse round trip, lookups, AND / OR / part queries, and parse
// robustness on every truncation and on random mutations.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "signcom/index/gloss_index.h"

namespace signcom::index {
namespace {

constexpr PartMask kRight = part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers);
constexpr PartMask kLeft = part_bit(BodyPart::LeftUpper) | part_bit(BodyPart::LeftFingers);
constexpr PartMask kFace = part_bit(BodyPart::Face);

IndexEntry entry(std::string gloss, std::uint32_t seq, std::uint32_t in, std::uint32_t out, PartMask parts,
                 std::string tier, std::vector<std::pair<std::string, std::string>> fields = {}) {
  return IndexEntry{std::move(gloss), seq, in, out, parts, std::move(tier), std::move(fields)};
}

// Two takes: the right hand signs BONJOUR then MERCI; the left hand holds a POINT overlapping
// MERCI in take 0; the face shows a "question" expression.
GlossIndexBuilder small_builder() {
  GlossIndexBuilder b;
  b.add(entry("MERCI", 0, 50, 90, kRight, "RH-gloss", {{"phonetic", "B-hand"}, {"grammatical", "none"}}));
  b.add(entry("BONJOUR", 0, 10, 40, kRight, "RH-gloss", {{"phonetic", "flat"}}));
  b.add(entry("POINT", 0, 70, 120, kLeft, "LH-gloss"));
  b.add(entry("BONJOUR", 1, 0, 30, kRight, "RH-gloss"));
  b.add(entry("POINT", 1, 30, 60, kLeft, "LH-gloss"));  // touches BONJOUR at frame 30: no overlap
  b.add(entry("QUESTION", 0, 60, 75, kFace, "Face-gloss"));
  b.add(entry("BONJOUR", 0, 100, 130, kRight | kLeft, "BH-gloss"));
  return b;
}

GlossIndex small_index() {
  auto idx = small_builder().build();
  EXPECT_TRUE(idx.has_value()) << (idx ? "" : idx.error().to_string());
  return idx ? std::move(*idx) : GlossIndex{};
}

TEST(GlossIndex, RoundTripKeepsEveryEntry) {
  const GlossIndex idx = small_index();
  EXPECT_EQ(idx.gloss_count(), 4u);
  EXPECT_EQ(idx.motion_count(), 7u);
  EXPECT_EQ(idx.tier_count(), 4u);
  const auto list = idx.list_glosses();
  ASSERT_EQ(list.size(), 4u);
  EXPECT_EQ(list[0].gloss, "BONJOUR");
  EXPECT_EQ(list[0].count, 3u);
  EXPECT_EQ(list[1].gloss, "MERCI");
  EXPECT_EQ(list[2].gloss, "POINT");
  EXPECT_EQ(list[2].count, 2u);
  EXPECT_EQ(list[3].gloss, "QUESTION");

  const auto merci = idx.find("MERCI");
  ASSERT_EQ(merci.size(), 1u);
  EXPECT_EQ(merci[0].sequence, 0u);
  EXPECT_EQ(merci[0].frame_in, 50u);
  EXPECT_EQ(merci[0].frame_out, 90u);
  EXPECT_EQ(merci[0].frame_count(), 40u);
  EXPECT_EQ(merci[0].parts, kRight);
  EXPECT_EQ(idx.tier_name(merci[0].tier), "RH-gloss");
  EXPECT_EQ(idx.gloss_name(merci[0].gloss), "MERCI");
  ASSERT_EQ(merci[0].field_count, 2u);
  EXPECT_EQ(idx.field(merci[0], 0).key, "phonetic");
  EXPECT_EQ(idx.field(merci[0], 0).value, "B-hand");
  EXPECT_EQ(idx.field_value(merci[0], "grammatical"), "none");
  EXPECT_EQ(idx.field_value(merci[0], "other"), std::nullopt);
}

TEST(GlossIndex, InstancesSortedBySequenceThenFrame) {
  const GlossIndex idx = small_index();
  const auto b = idx.find("BONJOUR");
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0].sequence, 0u);
  EXPECT_EQ(b[0].frame_in, 10u);
  EXPECT_EQ(idx.field_value(b[0], "phonetic"), "flat");
  EXPECT_EQ(b[1].sequence, 0u);
  EXPECT_EQ(b[1].frame_in, 100u);
  EXPECT_EQ(idx.tier_name(b[1].tier), "BH-gloss");
  EXPECT_EQ(b[2].sequence, 1u);
}

TEST(GlossIndex, LookupIsExactAndCaseSensitive) {
  const GlossIndex idx = small_index();
  EXPECT_TRUE(idx.find("merci").empty());
  EXPECT_TRUE(idx.find("MERC").empty());
  EXPECT_TRUE(idx.find("MERCII").empty());
  EXPECT_TRUE(idx.find("").empty());
  EXPECT_TRUE(idx.find("ZZZ").empty());
  EXPECT_TRUE(idx.find("AAA").empty());
  EXPECT_EQ(idx.find_gloss("POINT"), 2u);
}

TEST(GlossIndex, SerialisationIgnoresInsertionOrder) {
  GlossIndexBuilder a = small_builder();
  GlossIndexBuilder b;
  std::vector<IndexEntry> rev = {
      entry("BONJOUR", 0, 100, 130, kRight | kLeft, "BH-gloss"),
      entry("QUESTION", 0, 60, 75, kFace, "Face-gloss"),
      entry("POINT", 1, 30, 60, kLeft, "LH-gloss"),
      entry("BONJOUR", 1, 0, 30, kRight, "RH-gloss"),
      entry("POINT", 0, 70, 120, kLeft, "LH-gloss"),
      entry("BONJOUR", 0, 10, 40, kRight, "RH-gloss", {{"phonetic", "flat"}}),
      entry("MERCI", 0, 50, 90, kRight, "RH-gloss", {{"phonetic", "B-hand"}, {"grammatical", "none"}})};
  for (auto& e : rev) b.add(std::move(e));
  EXPECT_EQ(a.serialise().value(), b.serialise().value());
}

TEST(GlossIndex, FrozenBytesOfVersion1) {
  // A one-entry index, byte by byte (docs/index-format.md): changing the layout must change this test.
  GlossIndexBuilder b;
  b.add(entry("AB", 3, 5, 9, kRight, "T", {{"k", "v"}}));
  const std::vector<std::uint8_t> expected = {
      'S', 'C', 'I', 'X', 1,   0, 0, 0,                             // magic, version 1, flags 0
      1,   0,   0,   0,   1,   0, 0, 0,                             // 1 gloss, 1 motion
      1,   0,   0,   0,   1,   0, 0, 0,                             // 1 tier, 1 field
      5,   0,   0,   0,   101, 0, 0, 0,                             // 5 string bytes, 101 bytes in all
      1,   0,   0,   0,   2,   0, 0, 0, 0, 0, 0, 0, 1,    0, 0, 0,  // gloss "AB" at string 1, motions [0, +1)
      0,   0,   0,   0,   1,   0, 0, 0,                             // tier "T" at string 0
      3,   0,   0,   0,   5,   0, 0, 0, 9, 0, 0, 0, 0x18, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0,  // motion
      3,   0,   0,   0,   1,   0, 0, 0, 4, 0, 0, 0, 1,    0, 0, 0,                          // field "k" = "v"
      'T', 'A', 'B', 'k', 'v'};
  const auto blob = b.serialise().value();
  ASSERT_EQ(blob.size(), expected.size());
  for (std::size_t i = 0; i < blob.size(); ++i)
    EXPECT_EQ(std::to_integer<std::uint8_t>(blob[i]), expected[i]) << "byte " << i;
}

TEST(GlossIndex, EmptyIndexRoundTrips) {
  const auto idx = GlossIndexBuilder{}.build();
  ASSERT_TRUE(idx.has_value());
  EXPECT_EQ(idx->gloss_count(), 0u);
  EXPECT_TRUE(idx->find("X").empty());
  const std::string_view q[] = {"X"};
  EXPECT_TRUE(idx->all_of(q).empty());
}

TEST(GlossIndex, CopyKeepsViewsValid) {
  GlossIndex copy;
  {
    const GlossIndex idx = small_index();
    copy = idx;
  }
  const auto m = copy.find("MERCI");
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(copy.field_value(m[0], "phonetic"), "B-hand");
}

TEST(GlossIndexBuilder, RejectsBadEntries) {
  auto check = [](IndexEntry e, std::string_view what) {
    GlossIndexBuilder b;
    b.add(entry("OK", 0, 0, 1, kRight, "T"));
    b.add(std::move(e));
    const auto r = b.serialise();
    ASSERT_FALSE(r.has_value()) << what;
    EXPECT_EQ(r.error().code, ErrorCode::bad_value) << what;
    EXPECT_EQ(r.error().where, "index entry 1") << what;
  };
  check(entry("", 0, 0, 1, kRight, "T"), "empty gloss");
  check(entry("X", 0, 5, 5, kRight, "T"), "empty range");
  check(entry("X", 0, 6, 5, kRight, "T"), "reversed range");
  check(entry("X", 0, 0, 5, 0, "T"), "no parts");
  check(entry("X", 0, 0, 5, 0x8000, "T"), "unknown part");
  check(entry("X", 0, 0, 5, kRight, "T", {{"", "v"}}), "empty key");
}

// ---- Queries.

TEST(GlossQuery, AnyOfIsTheUnionInQueryOrder) {
  const GlossIndex idx = small_index();
  const std::string_view q[] = {"POINT", "MERCI", "NOPE", "POINT"};
  const auto r = idx.any_of(q);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(idx.gloss_name(r[0].gloss), "POINT");
  EXPECT_EQ(idx.gloss_name(r[1].gloss), "POINT");
  EXPECT_EQ(idx.gloss_name(r[2].gloss), "MERCI");
}

TEST(GlossQuery, AllOfFindsOverlapAcrossChannels) {
  const GlossIndex idx = small_index();
  const std::string_view q[] = {"MERCI", "POINT"};
  const auto r = idx.all_of(q);
  // MERCI [50,90) and POINT [70,120) in take 0; take 1's BONJOUR/POINT only touch.
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(idx.gloss_name(r[0].gloss), "MERCI");
  EXPECT_EQ(idx.gloss_name(r[1].gloss), "POINT");
  EXPECT_EQ(r[1].sequence, 0u);
  EXPECT_EQ(r[1].frame_in, 70u);

  // Same answer in either order, members follow the query order.
  const std::string_view q2[] = {"POINT", "MERCI"};
  const auto r2 = idx.all_of(q2);
  ASSERT_EQ(r2.size(), 2u);
  EXPECT_EQ(idx.gloss_name(r2[0].gloss), "POINT");
  EXPECT_EQ(idx.gloss_name(r2[1].gloss), "MERCI");
}

TEST(GlossQuery, AllOfHalfOpenRangesDoNotOverlapWhenTouching) {
  const GlossIndex idx = small_index();
  const std::string_view q[] = {"BONJOUR", "POINT"};
  const auto r = idx.all_of(q);
  // Take 0: BONJOUR [100,130) (both hands) overlaps POINT [70,120). Take 1: [0,30) and [30,60) touch.
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].sequence, 0u);
  EXPECT_EQ(r[0].frame_in, 100u);
}

TEST(GlossQuery, AllOfThreeGlossesNeedsOneCommonFrame) {
  const GlossIndex idx = small_index();
  // MERCI [50,90), POINT [70,120), QUESTION [60,75): common frames [70,75).
  const std::string_view q[] = {"QUESTION", "MERCI", "POINT"};
  const auto r = idx.all_of(q);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(idx.gloss_name(r[0].gloss), "QUESTION");
  EXPECT_EQ(idx.gloss_name(r[1].gloss), "MERCI");
  EXPECT_EQ(idx.gloss_name(r[2].gloss), "POINT");

  // Pairwise overlaps without a common frame give no match.
  GlossIndexBuilder b;
  b.add(entry("A", 0, 0, 10, kRight, "R"));
  b.add(entry("B", 0, 5, 15, kLeft, "L"));
  b.add(entry("C", 0, 12, 20, kFace, "F"));  // overlaps B only
  b.add(entry("C", 0, 8, 9, kFace, "F"));    // overlaps A and B: a match
  const auto i2 = b.build().value();
  const std::string_view q3[] = {"A", "B", "C"};
  const auto r3 = i2.all_of(q3);
  ASSERT_EQ(r3.size(), 3u);
  EXPECT_EQ(r3[2].frame_in, 8u);
}

TEST(GlossQuery, AllOfCountsEveryCombinationOnce) {
  GlossIndexBuilder b;
  // Two A and two B that all overlap: four matches, each once, whatever the starts.
  b.add(entry("A", 0, 0, 100, kRight, "R"));
  b.add(entry("A", 0, 10, 100, kRight, "R"));
  b.add(entry("B", 0, 10, 100, kLeft, "L"));
  b.add(entry("B", 0, 20, 100, kLeft, "L"));
  const auto idx = b.build().value();
  const std::string_view q[] = {"A", "B"};
  EXPECT_EQ(idx.query_all(q, {}, {}), 4u);
  const auto r = idx.all_of(q);
  ASSERT_EQ(r.size(), 8u);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t i = 0; i < r.size(); i += 2) pairs.emplace_back(r[i].frame_in, r[i + 1].frame_in);
  std::sort(pairs.begin(), pairs.end());
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> want = {{0, 10}, {0, 20}, {10, 10}, {10, 20}};
  EXPECT_EQ(pairs, want);

  // The same gloss twice needs two distinct instances.
  const std::string_view aa[] = {"A", "A"};
  EXPECT_EQ(idx.query_all(aa, {}, {}), 2u);  // (a0, a1) and (a1, a0)
  GlossIndexBuilder one;
  one.add(entry("A", 0, 0, 100, kRight, "R"));
  EXPECT_EQ(one.build().value().query_all(aa, {}, {}), 0u);
}

TEST(GlossQuery, AllOfNeedsTheSameSequence) {
  GlossIndexBuilder b;
  b.add(entry("A", 0, 0, 100, kRight, "R"));
  b.add(entry("B", 1, 0, 100, kLeft, "L"));
  const auto idx = b.build().value();
  const std::string_view q[] = {"A", "B"};
  EXPECT_EQ(idx.query_all(q, {}, {}), 0u);
  const std::string_view unknown[] = {"A", "Z"};
  EXPECT_EQ(idx.query_all(unknown, {}, {}), 0u);
  const std::string_view single[] = {"A"};
  EXPECT_EQ(idx.all_of(single).size(), 1u);
  EXPECT_EQ(idx.query_all({}, {}, {}), 0u);
}

TEST(GlossQuery, AllOfWritesOnlyWholeMatchesThatFit) {
  const GlossIndex idx = small_index();
  const std::string_view q[] = {"MERCI", "POINT"};
  std::array<MotionId, 3> out{};
  out.fill(MotionId{.gloss = 99});
  EXPECT_EQ(idx.query_all(q, {}, std::span<MotionId>(out.data(), 1)), 1u);
  EXPECT_EQ(out[0].gloss, 99u);  // half a match is never written
  EXPECT_EQ(idx.query_all(q, {}, out), 1u);
  EXPECT_EQ(idx.gloss_name(out[0].gloss), "MERCI");
  EXPECT_EQ(out[2].gloss, 99u);
}

TEST(GlossQuery, PartFilterIntersectsOrWithin) {
  const GlossIndex idx = small_index();
  const std::string_view q[] = {"BONJOUR"};
  // BONJOUR: two right-hand instances and one with both hands.
  EXPECT_EQ(idx.any_of(q, {kRight, PartMatch::intersects}).size(), 3u);
  EXPECT_EQ(idx.any_of(q, {kRight, PartMatch::within}).size(), 2u);
  EXPECT_EQ(idx.any_of(q, {kLeft, PartMatch::intersects}).size(), 1u);
  EXPECT_EQ(idx.any_of(q, {kLeft, PartMatch::within}).size(), 0u);
  EXPECT_EQ(idx.any_of(q, {kUpperBodyMask, PartMatch::within}).size(), 3u);
  EXPECT_EQ(idx.any_of(q, {kFace, PartMatch::intersects}).size(), 0u);

  // In AND every member must pass: the left-hand POINT fails a right-hand filter.
  const std::string_view q2[] = {"MERCI", "POINT"};
  EXPECT_EQ(idx.all_of(q2, {kRight, PartMatch::within}).size(), 0u);
  EXPECT_EQ(idx.all_of(q2, {kRight | kLeft, PartMatch::within}).size(), 2u);
}

// ---- Robustness.

TEST(GlossIndexParse, RejectsEveryTruncation) {
  const auto blob = small_builder().serialise().value();
  ASSERT_TRUE(GlossIndex::parse(blob).has_value());
  for (std::size_t n = 0; n < blob.size(); ++n) {
    const auto r = GlossIndex::parse(std::span<const std::byte>(blob.data(), n));
    ASSERT_FALSE(r.has_value()) << "prefix of " << n << " bytes";
    EXPECT_EQ(r.error().code, ErrorCode::truncated) << n << ": " << r.error().to_string();
    EXPECT_TRUE(r.error().where.starts_with("index@byte ")) << r.error().where;
  }
  auto longer = blob;
  longer.push_back(std::byte{0});
  const auto r = GlossIndex::parse(longer);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::bad_value);
  EXPECT_EQ(r.error().where, "index@byte " + std::to_string(blob.size()));
}

TEST(GlossIndexParse, DistinctCodesForHeaderErrors) {
  auto blob = small_builder().serialise().value();
  auto bad = blob;
  bad[0] = std::byte{'X'};
  EXPECT_EQ(GlossIndex::parse(bad).error().code, ErrorCode::bad_magic);
  bad = blob;
  bad[4] = std::byte{2};
  const auto v = GlossIndex::parse(bad);
  EXPECT_EQ(v.error().code, ErrorCode::bad_version);
  EXPECT_EQ(v.error().where, "index@byte 4");
  EXPECT_NE(v.error().message.find("unsupported index version 2"), std::string::npos);
  bad = blob;
  bad[6] = std::byte{1};
  EXPECT_EQ(GlossIndex::parse(bad).error().code, ErrorCode::unsupported);
}

TEST(GlossIndexParse, NamesTheOffsetOfABadReference) {
  auto blob = small_builder().serialise().value();
  // Gloss 0's name offset (byte 32) pointing far outside the string table.
  blob[35] = std::byte{0x7f};
  const auto r = GlossIndex::parse(blob);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::out_of_bounds);
  EXPECT_EQ(r.error().where, "index@byte 32");
}

TEST(GlossIndexParse, RandomMutationsNeverCrash) {
  const auto blob = small_builder().serialise().value();
  std::mt19937 rng(12345);
  std::size_t accepted = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    auto m = blob;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) m[rng() % m.size()] = static_cast<std::byte>(rng() & 0xffu);
    const auto r = GlossIndex::parse(m);
    if (!r) {
      EXPECT_FALSE(r.error().where.empty());
      continue;
    }
    ++accepted;
    // Whatever parses must answer every query within its own tables.
    for (const GlossCount& g : r->list_glosses()) {
      for (const MotionId& mo : r->find(g.gloss)) {
        EXPECT_LT(mo.frame_in, mo.frame_out);
        EXPECT_LT(mo.tier, r->tier_count());
        for (std::uint32_t f = 0; f < mo.field_count; ++f) (void)r->field(mo, f);
      }
      const std::string_view q[] = {g.gloss, r->list_glosses().front().gloss};
      (void)r->all_of(q);
    }
  }
  // Some mutations only change values (frames, string bytes): those must still parse.
  EXPECT_GT(accepted, 0u);
}

TEST(GlossIndexParse, RandomBytesNeverCrash) {
  std::mt19937 rng(7);
  for (int iter = 0; iter < 5000; ++iter) {
    std::vector<std::byte> b(rng() % 200);
    for (auto& x : b) x = static_cast<std::byte>(rng() & 0xffu);
    if (b.size() >= 4 && iter % 2 == 0) std::memcpy(b.data(), "SCIX", 4);
    if (b.size() >= 8 && iter % 4 == 0) b[4] = std::byte{1}, b[5] = b[6] = b[7] = std::byte{0};
    (void)GlossIndex::parse(b);
  }
}

}  // namespace
}  // namespace signcom::index
