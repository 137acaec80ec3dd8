// signcom-player: options, the executable end to end on the sample pack, errors, and no allocation
// in the frame loop after warm-up (a counting operator new in this binary).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../plan/plan_test_util.h"
#include "alloc_counter.h"
#include "signcom/app/frame_loop.h"
#include "signcom/app/options.h"
#include "signcom/app/player.h"

namespace signcom::app {
namespace {

Result<PlayerOptions> parse(std::initializer_list<std::string_view> a) {
  std::vector<std::string_view> v(a);
  return parse_options(v);
}

TEST(PlayerOptions, ParsesAndRefuses) {
  auto o = parse({"--pack", "p.scpk", "--say", "MOI AMI", "--fps", "30", "--duration", "2.5", "--fingerspell",
                  "--realtime", "--stats-json", "s.json", "--plan-json", "p.json"});
  ASSERT_TRUE(o.has_value()) << o.error().to_string();
  EXPECT_EQ(o->pack, "p.scpk");
  EXPECT_EQ(*o->say, "MOI AMI");
  EXPECT_EQ(o->fps, 30.0);
  EXPECT_EQ(*o->duration, 2.5);
  EXPECT_TRUE(o->fingerspell && o->realtime);
  EXPECT_EQ(o->display, "none");
  EXPECT_FALSE(parse({"--pack", "p", "--say", "A", "--fps", "0"}).has_value());
  EXPECT_FALSE(parse({"--pack", "p", "--say", "A", "--fps", "x"}).has_value());
  EXPECT_FALSE(parse({"--pack", "p", "--say", "A", "--script", "s"}).has_value());
  EXPECT_FALSE(parse({"--pack", "p"}).has_value());
  // Without --pack the pack is searched for (installed, then the checkout's build/demo/sample.scpk):
  // test_pack_search.
  auto u = parse({"--pack", "p", "--say", "A", "--bogus"});
  ASSERT_FALSE(u.has_value());
  EXPECT_NE(u.error().message.find("--bogus"), std::string::npos);
  EXPECT_FALSE(parse({"--pack", "p", "--say"}).has_value());
}

std::string run(const std::string& args, int& status) {
  const std::filesystem::path log = std::filesystem::path(SIGNCOM_BINARY_DIR) / "app_test_stderr.txt";
  const std::string cmd =
      std::string("\"") + SIGNCOM_PLAYER + "\" " + args + " > /dev/null 2> \"" + log.string() + "\"";
  const int rc = std::system(cmd.c_str());
  status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream f(log);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class PlayerSample : public ::testing::Test {
 protected:
  void SetUp() override {
    pack_ = test::sample_pack_path();
    if (pack_.empty()) GTEST_SKIP() << "assets/corpus or signcom-dbtool missing";
  }
  std::filesystem::path pack_;
};

TEST_F(PlayerSample, EndToEndDisplayNone) {
  const auto dir = std::filesystem::path(SIGNCOM_BINARY_DIR);
  const auto stats = dir / "app_test_stats.json", plan = dir / "app_test_plan.json";
  std::filesystem::remove(stats);
  std::filesystem::remove(plan);
  int status = -1;
  const std::string err =
      run("--pack \"" + pack_.string() +
              "\" --display none --say \"MOI INVITER AMI BEAUCOUP . TOI VOULOIR QUOI ?\" --stats-json \"" +
              stats.string() + "\" --plan-json \"" + plan.string() + "\"",
          status);
  ASSERT_EQ(status, 0) << err;
  std::ifstream sf(stats), pf(plan);
  const auto s = nlohmann::json::parse(sf);
  const auto p = nlohmann::json::parse(pf);
  for (const char* k : {"frames", "underruns", "anim_us_p50", "anim_us_p99", "resident_bytes_max"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["underruns"].get<int>(), 0);
  EXPECT_EQ(s["stream_underruns"].get<int>(), 0);
  EXPECT_GT(s["resident_bytes_max"].get<double>(), 0.0);
  const double duration = p["duration_s"].get<double>() + 0.5;
  EXPECT_EQ(s["frames"].get<long>(), static_cast<long>(std::floor(duration * 60.0)) + 1);
  ASSERT_EQ(p["signs"].size(), 7u);
  EXPECT_EQ(p["signs"][1]["gloss"], "INVITER");
  for (const auto& sign : p["signs"]) {
    EXPECT_TRUE(sign.contains("motion_ids"));
    EXPECT_LT(sign["frame_in"].get<int>(), sign["frame_out"].get<int>());
    EXPECT_LT(sign["start_s"].get<double>(), sign["end_s"].get<double>());
    EXPECT_GE(sign["join_cost"].get<double>(), 0.0);
  }
}

TEST_F(PlayerSample, ScriptRuns) {
  int status = -1;
  const std::string err = run("--pack \"" + pack_.string() + "\" --script \"" + SIGNCOM_SOURCE_DIR +
                                  "/assets/stories/dialogue.scn\" --duration 1",
                              status);
  EXPECT_EQ(status, 0) << err;
}

TEST_F(PlayerSample, ErrorsExitOne) {
  int status = -1;
  std::string err = run("--pack \"" + pack_.string() + "\" --say \"MOI PARIS\"", status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(err.find("unknown gloss 'PARIS'"), std::string::npos) << err;
  err = run("--pack \"" + pack_.string() + "\" --say \"MOI PARIS\" --fingerspell --duration 0.5", status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_NE(err.find("fingerspelling 'PARIS'"), std::string::npos) << err;
  err = run("--pack \"" + pack_.string() + "\" --say MOI --display bogus", status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(err.find("found 'bogus'"), std::string::npos) << err;
  err = run("--pack /nonexistent.scpk --say MOI", status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(err.find("nonexistent"), std::string::npos) << err;
}

TEST_F(PlayerSample, FrameLoopDoesNotAllocateAfterWarmUp) {
  PlayerOptions o;
  o.pack = pack_.string();
  o.say = "MOI INVITER AMI . TOI VOULOIR QUOI ? BEN MOI AIMER(reverse) JUS-ORANGE .";
  std::stringstream log;
  auto session = open_session(o, log);
  ASSERT_TRUE(session.has_value()) << session.error().to_string();
  NullSink sink;
  FrameLoopConfig fc;
  fc.duration = session->duration;
  FrameLoop loop(*session->timeline, sink, session->streamer.get(), fc);
  loop.preroll();
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(loop.step());
  const std::size_t before = test::thread_allocations();
  while (loop.step()) {
  }
  const std::size_t after = test::thread_allocations();
  EXPECT_EQ(after - before, 0u) << "allocations in " << loop.frame() << " frames";
  const LoopStats st = loop.stats();
  EXPECT_EQ(st.frames, loop.frame_count());
  EXPECT_EQ(st.underruns, 0u);
  EXPECT_EQ(sink.frames(), st.frames);
}

}  // namespace
}  // namespace signcom::app
