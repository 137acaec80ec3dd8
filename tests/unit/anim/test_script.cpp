// The scenario script: statements into timelines, errors with line:column, mutations never crash,
// and the two stories of assets/stories parsed against the sample pack's index (packed here by the
// real signcom-dbtool; skipped while assets/corpus is missing).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "anim_fixtures.h"
#include "signcom/anim/script.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/synth/skeleton.h"

namespace signcom::anim {
namespace {

std::optional<MotionRef> stub_lookup(std::string_view gloss, std::uint32_t k) {
  const PartMask rh = part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers);
  if (gloss == "AMI" && k < 2) return MotionRef{0, 100 + 50 * k, 150 + 50 * k, 100.0, rh};
  if (gloss == "AIMER" && k == 0) return MotionRef{1, 0, 81, 100.0, rh};
  return std::nullopt;
}

Result<Timeline> parse(std::string_view text) {
  ScriptOptions o;
  o.name = "t.scn";
  o.lookup = stub_lookup;
  return parse_script(text, synth::make_signer_skeleton(), o);
}

TEST(Script, ParsesControllersBlendersAndTimes) {
  auto tl = parse(
      "# a comment\n"
      "at 0 idle parts=All seed=3\n"
      "blender name=hands priority=2 {\n"
      "  at 0.5 play AMI#1 parts=RightUpper,RightFingers fade=0.1,0.2 style=reverse speed=2 trim=0.01,0\n"
      "  after -0.1 play AIMER fade=0.1 # trailing comment\n"
      "  at +0.2 ik RightUpper target=(-20,130,30) pole=(0,-1,0) dur=0.8 weight=0.5\n"
      "  blender priority=5 {\n"
      "    at +0 keys parts=Head interp=squad {\n"
      "      key 0 Head=(0,0,0)\n"
      "      key 0.5 Head=(0,10,0) Neck=(5,0,0)\n"
      "    }\n"
      "  }\n"
      "}\n");
  ASSERT_TRUE(tl) << tl.error().to_string();
  ASSERT_EQ(tl->controller_count(), 5u);
  EXPECT_EQ(tl->blender_count(), 3u);
  const auto play = tl->controller(1);
  EXPECT_EQ(play.spec->label, "AMI#1");
  const auto& p = std::get<PlaybackParams>(play.spec->params);
  EXPECT_EQ(p.style, PlayStyle::reverse);
  EXPECT_EQ(p.motion.frame_in, 150u);
  EXPECT_DOUBLE_EQ(play.start, 0.5);
  // 49 frames less 1 trimmed at 200 frames/s: 0.24 s.
  EXPECT_NEAR(play.end, 0.74, 1e-9);
  EXPECT_NEAR(tl->controller(2).start, 0.64, 1e-9);  // after AMI's end, 0.1 s overlap
  EXPECT_NEAR(tl->controller(3).start, 0.84, 1e-9);  // 0.2 after AIMER's start
  EXPECT_NEAR(tl->controller(4).start, 0.64, 1e-9);  // +0 from the last play (AIMER)
  EXPECT_TRUE(std::holds_alternative<IkParams>(tl->controller(3).spec->params));
  EXPECT_EQ(tl->controller(0).end, kForever);
}

struct BadCase {
  const char* text;
  const char* where;
  ErrorCode code;
};

TEST(Script, ErrorsGiveLineColumnAndWhatWasExpected) {
  const BadCase cases[] = {
      {"at x play AMI\n", "t.scn:1:4", ErrorCode::syntax},
      {"at 0 dance\n", "t.scn:1:6", ErrorCode::syntax},
      {"at 0 play NOPE\n", "t.scn:1:11", ErrorCode::not_found},
      {"at 0 play AMI#7\n", "t.scn:1:11", ErrorCode::not_found},
      {"\n  at 0 play AMI parts=Elbow\n", "t.scn:2:23", ErrorCode::not_found},
      {"at 0 play AMI fade=0.1,\n", "t.scn:1:24", ErrorCode::syntax},
      {"at 0 play AMI style=sideways\n", "t.scn:1:21", ErrorCode::syntax},
      {"at 0 ik RightUpper dur=1\n", "t.scn:1:6", ErrorCode::syntax},
      {"at 0 ik RightUpper target=(1,2)\n", "t.scn:1:31", ErrorCode::syntax},
      {"blender {\n at 0 play AMI\n", "t.scn:3:1", ErrorCode::syntax},
      {"}\n", "t.scn:1:1", ErrorCode::syntax},
      {"at 0 play AMI speed=-1\n", "t.scn:1:6", ErrorCode::bad_value},
      {"at 0 keys parts=Head {\n key 1 Head=(0,0,0)\n key 0.5 Head=(0,0,0)\n}\n", "t.scn:1:6",
       ErrorCode::bad_value},
      {"at 0 keys parts=Head {\n key 1 Elbow=(0,0,0)\n}\n", "t.scn:2:8", ErrorCode::not_found},
      {"at 0 play AMI extra\n", "t.scn:1:20", ErrorCode::syntax},
      {"at 0 idle speed=2\n", "t.scn:1:11", ErrorCode::syntax},
  };
  for (const BadCase& c : cases) {
    auto r = parse(c.text);
    ASSERT_FALSE(r) << c.text;
    EXPECT_EQ(r.error().where, c.where) << c.text << " -> " << r.error().to_string();
    EXPECT_EQ(r.error().code, c.code) << c.text << " -> " << r.error().to_string();
    EXPECT_FALSE(r.error().message.empty());
  }
  auto r = parse("at 0 play AMI fade=0.1,\n");
  EXPECT_NE(r.error().message.find("expected"), std::string::npos) << r.error().message;
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Script, MutatedStoriesNeverCrash) {
  const std::string base =
      read_file(std::filesystem::path(SIGNCOM_SOURCE_DIR) / "assets/stories/dialogue.scn");
  ASSERT_FALSE(base.empty());
  const auto any_lookup = [](std::string_view, std::uint32_t k) -> std::optional<MotionRef> {
    if (k > 8) return std::nullopt;
    return MotionRef{k, 10, 90, 100.0, part_bit(BodyPart::RightUpper)};
  };
  ScriptOptions o;
  o.lookup = any_lookup;
  const Skeleton s = synth::make_signer_skeleton();
  ASSERT_TRUE(parse_script(base, s, o)) << parse_script(base, s, o).error().to_string();
  std::mt19937 rng(1234);
  const std::string alphabet = "at+-.,=(){}#:\n 0123456789eEinfaAMIplayk";
  int ok = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string m = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !m.empty(); ++e) {
      const std::size_t at = rng() % m.size();
      switch (rng() % 4) {
        case 0:
          m[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          m.erase(at, 1 + rng() % 8);
          break;
        case 2:
          m.insert(at, 1, static_cast<char>(rng() % 256));
          break;
        default:
          m.resize(at);
          break;
      }
    }
    auto r = parse_script(m, s, o);
    if (r) {
      ++ok;
      std::vector<glm::quat> rot(s.joint_count());
      std::vector<glm::vec3> trans(s.joint_count());
      r->evaluate(1.0, PoseView{rot, trans});
    } else {
      EXPECT_FALSE(r.error().where.empty());
    }
  }
  EXPECT_GT(ok, 0);
}

// The stories against the sample corpus, packed by the real CLI.
TEST(Script, StoriesParseAgainstSamplePack) {
  const std::filesystem::path src(SIGNCOM_SOURCE_DIR);
  if (!std::filesystem::exists(src / "assets/corpus/corpus.toml")) GTEST_SKIP() << "assets/corpus is missing";
  const std::filesystem::path pack_path =
      std::filesystem::path(SIGNCOM_BINARY_DIR) / "anim_stories_sample.scpk";
  const std::string cmd = std::string("\"") + SIGNCOM_DBTOOL + "\" pack \"" +
                          (src / "assets/corpus/corpus.toml").string() + "\" -o \"" + pack_path.string() +
                          "\" > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  auto pack = pack::PackReader::open(pack_path);
  ASSERT_TRUE(pack) << pack.error().to_string();
  auto idx = index::GlossIndex::parse(pack->index_section());
  ASSERT_TRUE(idx) << idx.error().to_string();
  ASSERT_FALSE(pack->sequences().empty());
  ScriptOptions o;
  o.lookup = index_lookup(*idx, pack->sequences()[0].rate);
  for (const char* story : {"cocktail.scn", "dialogue.scn"}) {
    o.name = story;
    const std::string text = read_file(src / "assets/stories" / story);
    auto tl = parse_script(text, pack->skeleton(), o);
    ASSERT_TRUE(tl) << tl.error().to_string();
    EXPECT_GT(tl->controller_count(), 20u) << story;
    EXPECT_GT(tl->end_time(), 8.0) << story;
    EXPECT_LT(tl->end_time(), 40.0) << story;
    std::size_t reversed = 0;
    for (ControllerId i = 0; i < tl->controller_count(); ++i) {
      const auto* p = std::get_if<PlaybackParams>(&tl->controller(i).spec->params);
      if (p && p->style == PlayStyle::reverse) {
        ++reversed;
        EXPECT_EQ(tl->controller(i).spec->label, "AIMER#1");
      }
    }
    EXPECT_EQ(reversed, std::string(story) == "dialogue.scn" ? 1u : 0u);
  }
}

}  // namespace
}  // namespace signcom::anim
