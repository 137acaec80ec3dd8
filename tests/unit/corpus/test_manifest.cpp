// corpus.toml parsing: a good manifest, and every error path naming file:line:column and the key.

#include <gtest/gtest.h>

#include <string>

#include "signcom/corpus/manifest.h"

namespace signcom::corpus {
namespace {

constexpr std::string_view kGood = R"([corpus]
name = "tiny"
unit = "cm"
rate = 100

[[take]]
name = "t1"
bvh = "a/t1.bvh"
eaf = "t1.eaf"
c3d = "t1.c3d"
c3d_offset = -0.25
eaf_offset = 0.5
face_weights = "w.csv"

[[take]]
name = "t2"
bvh = "/abs/t2.bvh"
eaf = "t2.eaf"

[[parts]]
part = "RightFingers"
joints = ["RightHand?*", "RThumb*"]

[[parts]]
part = "RightUpper"
joints = ["Right*"]

[[parts]]
part = "Face"
markers = ["*Nose", "Brow?"]

[face]
reference_marker = "Nose"

[[tiers.gloss]]
tier = "RH"
parts = ["RightUpper", "RightFingers"]

[[tiers.gloss]]
tier = "BH"
parts = ["UpperBody"]

[[tiers.field]]
tier = "phon"
field = "phonetic"
gloss_tier = "RH"

[[tiers.field]]
tier = "gram"
field = "grammatical"

[quantisation]
rot_bits = 12
pos_bits = 18
fragment_frames = 128
)";

TEST(Manifest, ParsesEveryKey) {
  const auto m = parse_manifest(kGood, "dir/corpus.toml");
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  EXPECT_EQ(m->name, "tiny");
  EXPECT_EQ(m->unit, "cm");
  EXPECT_EQ(m->rate, 100.0);
  EXPECT_EQ(m->dir, "dir");
  ASSERT_EQ(m->takes.size(), 2u);
  EXPECT_EQ(m->takes[0].name, "t1");
  EXPECT_EQ(m->takes[0].bvh, std::filesystem::path("dir/a/t1.bvh"));
  EXPECT_EQ(m->takes[0].eaf, std::filesystem::path("dir/t1.eaf"));
  EXPECT_EQ(m->takes[0].c3d, std::filesystem::path("dir/t1.c3d"));
  EXPECT_EQ(m->takes[0].face_weights, std::filesystem::path("dir/w.csv"));
  EXPECT_EQ(m->takes[0].c3d_offset, -0.25);
  EXPECT_EQ(m->takes[0].eaf_offset, 0.5);
  EXPECT_EQ(m->takes[0].at.line, 6u);
  EXPECT_EQ(m->takes[1].bvh, std::filesystem::path("/abs/t2.bvh"));
  EXPECT_TRUE(m->takes[1].c3d.empty());
  EXPECT_EQ(m->takes[1].eaf_offset, 0.0);

  ASSERT_EQ(m->joint_rules.size(), 3u);
  EXPECT_EQ(m->joint_rules[0].pattern, "RightHand?*");
  EXPECT_EQ(m->joint_rules[0].part, BodyPart::RightFingers);
  EXPECT_EQ(m->joint_rules[1].pattern, "RThumb*");
  EXPECT_EQ(m->joint_rules[2].part, BodyPart::RightUpper);
  ASSERT_EQ(m->marker_rules.size(), 2u);
  EXPECT_EQ(m->marker_rules[1].pattern, "Brow?");
  EXPECT_EQ(m->marker_rules[1].part, BodyPart::Face);
  EXPECT_EQ(m->reference_marker, "Nose");

  ASSERT_EQ(m->gloss_tiers.size(), 2u);
  EXPECT_EQ(m->gloss_tiers[0].tier, "RH");
  EXPECT_EQ(m->gloss_tiers[0].parts, part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers));
  EXPECT_EQ(m->gloss_tiers[1].parts, kUpperBodyMask);
  ASSERT_EQ(m->field_tiers.size(), 2u);
  EXPECT_EQ(m->field_tiers[0].field, "phonetic");
  EXPECT_EQ(m->field_tiers[0].gloss_tier, "RH");
  EXPECT_TRUE(m->field_tiers[1].gloss_tier.empty());
  EXPECT_EQ(m->quantisation.rot_bits, 12);
  EXPECT_EQ(m->quantisation.pos_bits, 18);
  EXPECT_EQ(m->quantisation.fragment_frames, 128);
  EXPECT_EQ(m->where(m->takes[1].at), "dir/corpus.toml:15:1");
}

constexpr std::string_view kMinimal = R"([corpus]
name = "x"
rate = 50.5
[[take]]
name = "t"
bvh = "t.bvh"
eaf = "t.eaf"
[[parts]]
part = "LowerBody"
joints = ["*"]
[[tiers.gloss]]
tier = "G"
parts = ["All"]
)";

TEST(Manifest, DefaultsForOptionalTables) {
  const auto m = parse_manifest(kMinimal, "corpus.toml");
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  EXPECT_EQ(m->unit, "cm");
  EXPECT_EQ(m->rate, 50.5);
  EXPECT_EQ(m->reference_marker, "UpperNose");
  EXPECT_TRUE(m->marker_rules.empty());
  EXPECT_EQ(m->quantisation.rot_bits, 15);
  EXPECT_EQ(m->quantisation.pos_bits, 16);
  EXPECT_EQ(m->quantisation.fragment_frames, 128);
  EXPECT_EQ(m->gloss_tiers[0].parts, kAllPartsMask);
  EXPECT_EQ(m->dir, std::filesystem::path(""));
  EXPECT_EQ(m->takes[0].bvh, std::filesystem::path("t.bvh"));
}

// Replaces line `line` (1-based) of kMinimal with `text` (which may hold several lines), or inserts
// `text` before it when `insert`.
std::string edit(int line, std::string_view text, bool insert = false) {
  std::string out;
  int n = 1;
  std::size_t pos = 0;
  const std::string src(kMinimal);
  while (pos < src.size()) {
    const std::size_t end = src.find('\n', pos);
    const std::string l = src.substr(pos, end - pos);
    if (n == line) {
      out += std::string(text) + "\n";
      if (insert) out += l + "\n";
    } else {
      out += l + "\n";
    }
    pos = end + 1;
    ++n;
  }
  if (line >= n) out += std::string(text) + "\n";
  return out;
}

std::string replaced(std::string s, std::string_view from, std::string_view to) {
  const std::size_t at = s.find(from);
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

struct Bad {
  std::string text;
  ErrorCode code;
  std::string where;     // "corpus.toml:L:C"
  std::string contains;  // part of the message: the key and what was found
};

void expect_error(const Bad& b) {
  const auto m = parse_manifest(b.text, "corpus.toml");
  ASSERT_FALSE(m.has_value()) << "expected an error for:\n" << b.text;
  EXPECT_EQ(m.error().code, b.code) << m.error().to_string();
  if (b.where.ends_with(':'))
    EXPECT_TRUE(m.error().where.starts_with(b.where)) << m.error().to_string();
  else
    EXPECT_EQ(m.error().where, b.where) << m.error().to_string();
  EXPECT_NE(m.error().message.find(b.contains), std::string::npos)
      << "message '" << m.error().message << "' lacks '" << b.contains << "'";
}

TEST(ManifestErrors, SyntaxNamesLineAndColumn) {
  expect_error({edit(2, "name = \"x"), ErrorCode::syntax, "corpus.toml:2:", ""});
  const auto m = parse_manifest(edit(3, "rate = = 5"), "corpus.toml");
  ASSERT_FALSE(m.has_value());
  EXPECT_TRUE(m.error().where.starts_with("corpus.toml:3:")) << m.error().where;
}

TEST(ManifestErrors, UnknownKeysAreNamed) {
  expect_error(
      {edit(3, "rat = 100"), ErrorCode::bad_value, "corpus.toml:3:1", "unknown key 'rat' in [corpus]"});
  expect_error({edit(7, "eaf = \"t.eaf\"\neaf_ofset = 1"), ErrorCode::bad_value, "corpus.toml:8:1",
                "unknown key 'eaf_ofset' in [[take]] 1"});
  expect_error({edit(10, "joint = [\"*\"]"), ErrorCode::bad_value, "corpus.toml:10:1",
                "unknown key 'joint' in [[parts]] 1"});
  expect_error({edit(13, "parts = [\"All\"]\nchannel = 1"), ErrorCode::bad_value, "corpus.toml:14:1",
                "unknown key 'channel' in [[tiers.gloss]] 1"});
  expect_error({edit(14, "[extra]\nx = 1"), ErrorCode::bad_value, "corpus.toml:14:2",
                "unknown key 'extra' in the manifest"});
  expect_error({edit(14, "[face]\nreference = \"N\""), ErrorCode::bad_value, "corpus.toml:15:1",
                "unknown key 'reference' in [face]"});
  expect_error({edit(14, "[quantisation]\nrot_bit = 3"), ErrorCode::bad_value, "corpus.toml:15:1",
                "unknown key 'rot_bit' in [quantisation]"});
  expect_error({edit(14, "[[tiers.fields]]\ntier = \"x\""), ErrorCode::bad_value, "corpus.toml:14:9",
                "unknown key 'fields' in [tiers]"});
}

TEST(ManifestErrors, MissingKeysNameTheTable) {
  expect_error(
      {edit(2, "unit = \"cm\""), ErrorCode::not_found, "corpus.toml:1:1", "missing key 'name' in [corpus]"});
  expect_error(
      {edit(3, "unit = \"cm\""), ErrorCode::not_found, "corpus.toml:1:1", "missing key 'rate' in [corpus]"});
  expect_error({edit(6, "c3d = \"t.c3d\""), ErrorCode::not_found, "corpus.toml:4:1",
                "missing key 'bvh' in [[take]] 1"});
  expect_error({edit(7, "c3d = \"t.c3d\""), ErrorCode::not_found, "corpus.toml:4:1",
                "missing key 'eaf' in [[take]] 1"});
  expect_error(
      {edit(10, ""), ErrorCode::not_found, "corpus.toml:8:1", "missing key 'joints' in [[parts]] 1"});
  expect_error(
      {edit(13, ""), ErrorCode::not_found, "corpus.toml:11:1", "missing key 'parts' in [[tiers.gloss]] 1"});
  expect_error(
      {edit(12, ""), ErrorCode::not_found, "corpus.toml:11:1", "missing key 'tier' in [[tiers.gloss]] 1"});
}

TEST(ManifestErrors, MissingTables) {
  const auto no_take = std::string(
      "[corpus]\nname = \"x\"\nrate = 1\n[[parts]]\npart = \"Spine\"\njoints = [\"*\"]\n"
      "[[tiers.gloss]]\ntier = \"G\"\nparts = [\"All\"]\n");
  expect_error({no_take, ErrorCode::not_found, "corpus.toml:", "no [[take]]"});
  expect_error({std::string(kMinimal.substr(kMinimal.find("[[take]]"))), ErrorCode::not_found,
                "corpus.toml:", "missing table [corpus]"});
  expect_error({std::string(kMinimal.substr(0, kMinimal.find("[[tiers.gloss]]"))), ErrorCode::not_found,
                "corpus.toml:", "missing [[tiers.gloss]]"});
}

TEST(ManifestErrors, WrongTypesSayWhatWasFound) {
  expect_error({edit(2, "name = 3"), ErrorCode::bad_value, "corpus.toml:2:8",
                "key 'name' in [corpus]: found an integer, expected a string"});
  expect_error({edit(2, "name = \"\""), ErrorCode::bad_value, "corpus.toml:2:8", "found an empty string"});
  expect_error({edit(3, "rate = \"100\""), ErrorCode::bad_value, "corpus.toml:3:8",
                "key 'rate' in [corpus]: found a string, expected a number"});
  expect_error(
      {edit(3, "rate = -5"), ErrorCode::bad_value, "corpus.toml:3:8", "key 'rate' in [corpus]: found -5"});
  expect_error({edit(3, "rate = nan"), ErrorCode::bad_value, "corpus.toml:3:8", "non-finite"});
  expect_error({edit(3, "rate = 100\nunit = \"inch\""), ErrorCode::bad_value, "corpus.toml:4:8",
                "key 'unit' in [corpus]: found 'inch', expected \"mm\", \"cm\" or \"m\""});
  expect_error({edit(6, "bvh = [\"t.bvh\"]"), ErrorCode::bad_value, "corpus.toml:6:7",
                "key 'bvh' in [[take]] 1: found an array, expected a string"});
  expect_error({edit(7, "eaf = \"t.eaf\"\neaf_offset = true"), ErrorCode::bad_value, "corpus.toml:8:14",
                "key 'eaf_offset' in [[take]] 1: found a boolean, expected a number"});
  expect_error({edit(7, "eaf = \"t.eaf\"\nc3d_offset = 1.0"), ErrorCode::bad_value, "corpus.toml:8:14",
                "key 'c3d_offset' in [[take]] 1 without a 'c3d' file"});
  expect_error({edit(4, "[take]"), ErrorCode::bad_value, "corpus.toml:4:",
                "key 'take' in the manifest: found a table, expected an array of tables ([[take]])"});
  expect_error({edit(9, "part = \"RightHand\""), ErrorCode::bad_value, "corpus.toml:9:8",
                "key 'part' in [[parts]] 1: found 'RightHand', expected a leaf part"});
  expect_error({edit(10, "joints = \"*\""), ErrorCode::bad_value, "corpus.toml:10:10",
                "key 'joints' in [[parts]] 1: found a string, expected an array of strings"});
  expect_error({edit(10, "joints = [\"*\", 4]"), ErrorCode::bad_value, "corpus.toml:10:16",
                "key 'joints' in [[parts]] 1: found an integer, expected a non-empty string"});
  expect_error({edit(10, "joints = []"), ErrorCode::bad_value, "corpus.toml:10:10", "found an empty array"});
  expect_error({edit(10, "markers = [\"*\"]"), ErrorCode::bad_value, "corpus.toml:10:11",
                "key 'markers' in [[parts]] 1 for part LowerBody, expected 'joints'"});
  expect_error({edit(13, "parts = [\"All\", \"Hand\"]"), ErrorCode::bad_value, "corpus.toml:13:17",
                "key 'parts' in [[tiers.gloss]] 1: found 'Hand'"});
  expect_error({edit(14, "[quantisation]\nrot_bits = 3"), ErrorCode::bad_value, "corpus.toml:15:12",
                "key 'rot_bits' in [quantisation]: found 3, expected an integer 4..30"});
  expect_error({edit(14, "[quantisation]\nfragment_frames = 1.5"), ErrorCode::bad_value, "corpus.toml:15:19",
                "key 'fragment_frames' in [quantisation]: found a float"});
  expect_error({edit(14, "[face]\nreference_marker = 1"), ErrorCode::bad_value, "corpus.toml:15:20",
                "key 'reference_marker' in [face]: found an integer"});
  expect_error({edit(1, "face = 1", true), ErrorCode::bad_value, "corpus.toml:1:8",
                "key 'face' in the manifest: found an integer, expected a table"});
}

TEST(ManifestErrors, DuplicatesAndDanglingReferences) {
  expect_error({edit(8, "[[take]]\nname = \"t\"\nbvh = \"b\"\neaf = \"e\"", true), ErrorCode::bad_value,
                "corpus.toml:9:8", "key 'name' in [[take]] 2: found 't' again"});
  expect_error({edit(14, "[[tiers.gloss]]\ntier = \"G\"\nparts = [\"Head\"]"), ErrorCode::bad_value,
                "corpus.toml:15:8", "key 'tier' in [[tiers.gloss]] 2: found 'G' again"});
  expect_error({edit(14, "[[tiers.field]]\ntier = \"G\"\nfield = \"phonetic\""), ErrorCode::bad_value,
                "corpus.toml:15:8", "already a gloss or field tier"});
  expect_error({edit(14, "[[tiers.field]]\ntier = \"P\"\nfield = \"phonetic\"\ngloss_tier = \"RH\""),
                ErrorCode::not_found, "corpus.toml:17:14",
                "key 'gloss_tier' in [[tiers.field]] 1: found 'RH'"});
  expect_error({edit(14, "[[tiers.field]]\ntier = \"P\""), ErrorCode::not_found, "corpus.toml:14:1",
                "missing key 'field' in [[tiers.field]] 1"});
}

TEST(ManifestErrors, NoJointPatterns) {
  expect_error({replaced(edit(9, "part = \"Face\""), "joints = [\"*\"]", "markers = [\"*\"]"),
                ErrorCode::not_found, "corpus.toml:1:1", "no [[parts]] with joint patterns"});
}

TEST(Manifest, LoadNamesAMissingFile) {
  const auto m = load_manifest("/nonexistent/corpus.toml");
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().code, ErrorCode::io);
  EXPECT_EQ(m.error().where, "/nonexistent/corpus.toml");
}

TEST(Glob, StarAndQuestionMark) {
  EXPECT_TRUE(glob_match("RightHand*", "RightHand"));
  EXPECT_TRUE(glob_match("RightHand*", "RightHandIndex1"));
  EXPECT_FALSE(glob_match("RightHand?*", "RightHand"));
  EXPECT_TRUE(glob_match("RightHand?*", "RightHandThumb2"));
  EXPECT_FALSE(glob_match("RightHand*", "rightHand"));  // case-sensitive
  EXPECT_TRUE(glob_match("*", ""));
  EXPECT_TRUE(glob_match("*UpLeg", "LeftUpLeg"));
  EXPECT_FALSE(glob_match("*UpLeg", "LeftUpLegEnd"));
  EXPECT_TRUE(glob_match("*Hand*1", "LeftHandIndex1"));
  EXPECT_TRUE(glob_match("a*b*c", "aXbYbZc"));
  EXPECT_FALSE(glob_match("a*b*c", "aXbYbZ"));
  EXPECT_TRUE(glob_match("Spine", "Spine"));
  EXPECT_FALSE(glob_match("Spine", "Spine1"));
  EXPECT_FALSE(glob_match("?", ""));
  EXPECT_TRUE(glob_match("**?", "x"));
}

}  // namespace
}  // namespace signcom::corpus

namespace signcom::corpus {
namespace {

// The real-signer keys: [corpus] skeleton, [[take]] pose, [[lexicon]] (docs/manifest.md).
TEST(ManifestPose, PoseTakesAndLexicons) {
  const auto m = parse_manifest(
      "[corpus]\nname = \"x\"\nrate = 100\nskeleton = \"s.bvh\"\n"
      "[[take]]\nname = \"t\"\npose = \"t.pose\"\neaf = \"t.eaf\"\nglosses = [\"N\", \"T\"]\n"
      "[[lexicon]]\ndir = \"fs\"\nsigned_language = \"fsl\"\nparts = [\"RightUpper\"]\nexclude = [\"M\", "
      "\"N\"]\n"
      "[[parts]]\npart = \"Spine\"\njoints = [\"*\"]\n[[tiers.gloss]]\ntier = \"G\"\nparts = [\"All\"]\n",
      "dir/corpus.toml");
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  EXPECT_EQ(m->skeleton, std::filesystem::path("dir/s.bvh"));
  ASSERT_EQ(m->takes.size(), 1u);
  EXPECT_TRUE(m->takes[0].bvh.empty());
  EXPECT_EQ(m->takes[0].pose, std::filesystem::path("dir/t.pose"));
  EXPECT_EQ(m->takes[0].glosses, (std::vector<std::string>{"N", "T"}));
  EXPECT_EQ(m->takes[0].glosses_at.line, 9u);
  ASSERT_EQ(m->lexicons.size(), 1u);
  EXPECT_EQ(m->lexicons[0].dir, std::filesystem::path("dir/fs"));
  EXPECT_EQ(m->lexicons[0].signed_language, "fsl");
  EXPECT_EQ(m->lexicons[0].parts, part_bit(BodyPart::RightUpper));
  EXPECT_EQ(m->lexicons[0].exclude, (std::vector<std::string>{"M", "N"}));

  // A manifest of lexicons only needs no [tiers].
  const auto lex_only = parse_manifest(
      "[corpus]\nname = \"x\"\nrate = 100\n[[lexicon]]\ndir = \"fs\"\n[[parts]]\npart = \"Spine\"\njoints = "
      "[\"*\"]\n",
      "corpus.toml");
  ASSERT_TRUE(lex_only.has_value()) << lex_only.error().to_string();
  EXPECT_EQ(lex_only->lexicons[0].parts, kAllPartsMask);
}

TEST(ManifestPose, Errors) {
  expect_error({edit(6, "bvh = \"t.bvh\"\npose = \"t.pose\""), ErrorCode::bad_value,
                "corpus.toml:7:", "[[take]] 1 has both 'bvh' and 'pose'"});
  const std::string base =
      "[corpus]\nname = \"x\"\nrate = 100\n[[parts]]\npart = \"Spine\"\njoints = [\"*\"]\n";
  expect_error({base + "[[lexicon]]\ndir = \"fs\"\nfilter = \"x\"\n", ErrorCode::bad_value, "corpus.toml:9:1",
                "unknown key 'filter' in [[lexicon]] 1"});
  expect_error({edit(6, "bvh = \"t.bvh\"\nglosses = []"), ErrorCode::bad_value,
                "corpus.toml:7:", "key 'glosses' in [[take]] 1: found an empty array"});
  expect_error({edit(6, "bvh = \"t.bvh\"\npack = 0"), ErrorCode::bad_value,
                "corpus.toml:7:", "key 'pack' in [[take]] 1: found an integer, expected true or false"});
  expect_error({edit(6, "bvh = \"t.bvh\"\npack = false\nglosses = [\"N\"]"), ErrorCode::bad_value,
                "corpus.toml:8:", "[[take]] 1 has both 'glosses' and pack = false"});
  expect_error({edit(6, "bvh = \"t.bvh\"\nglosses = \"N\""), ErrorCode::bad_value, "corpus.toml:7:",
                "key 'glosses' in [[take]] 1: found a string, expected an array of strings"});
  expect_error({base + "[[lexicon]]\nsigned_language = \"x\"\n", ErrorCode::not_found,
                "corpus.toml:", "missing key 'dir' in [[lexicon]] 1"});
  expect_error({base + "[[lexicon]]\ndir = \"fs\"\nparts = [\"Wing\"]\n", ErrorCode::bad_value,
                "corpus.toml:9:", "key 'parts' in [[lexicon]] 1: found 'Wing'"});
}

}  // namespace
}  // namespace signcom::corpus
