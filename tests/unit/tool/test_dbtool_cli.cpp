// Runs the signcom-dbtool binary on real files and on the tiny hand-made corpus, and checks what it
// prints (JSON), what it writes (packs, BVH) and its exit status.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "signcom/import/bvh.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Run {
  int status = -1;
  std::string out;
};

Run run(const std::string& args) {
  Run r;
  const std::string cmd = std::string(SIGNCOM_DBTOOL) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

json run_json(const std::string& args, int expected_status = 0) {
  const Run r = run(args);
  EXPECT_EQ(r.status, expected_status) << args << "\n" << r.out;
  return json::parse(r.out, nullptr, false);
}

std::string data(const std::string& rel) {
  return std::string(SIGNCOM_TEST_DATA) + "/" + rel;
}

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

class Workdir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("signcom-cli-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

}  // namespace

TEST(DbtoolInspect, BvhJsonMatchesTheDataReadme) {
  const json j = run_json("inspect " + data("bvh/pirouette.bvh") + " --json");
  EXPECT_EQ(j["format"], "bvh");
  EXPECT_EQ(j["joints"], 43);
  EXPECT_EQ(j["frames"], 592);
  EXPECT_NEAR(j["frame_time"].get<double>(), 0.008333, 1e-6);
}

TEST(DbtoolInspect, C3dJsonNamesTheProcessor) {
  const std::pair<const char*, const char*> files[] = {{"c3d/Eb015pi.c3d", "intel"},
                                                       {"c3d/Eb015pr.c3d", "intel"},
                                                       {"c3d/Eb015vr.c3d", "dec"},
                                                       {"c3d/Eb015sr.c3d", "mips"}};
  for (const auto& [file, processor] : files) {
    const json j = run_json("inspect " + data(file) + " --json");
    EXPECT_EQ(j["format"], "c3d");
    EXPECT_EQ(j["processor"], processor) << file;
    EXPECT_EQ(j["points"], 26);
    EXPECT_EQ(j["frames"], 450);
    EXPECT_EQ(j["rate"], 50.0);
    EXPECT_EQ(j["labels"].size(), 26u);
  }
}

TEST(DbtoolInspect, EafJsonCountsTiersAndAnnotations) {
  const json j = run_json("inspect " + data("eaf/childproject.eaf") + " --json");
  EXPECT_EQ(j["format"], "eaf");
  EXPECT_EQ(j["version"], "3.0");
  EXPECT_EQ(j["tiers"].size(), 14u);
  EXPECT_EQ(j["annotations"], 514);
  std::size_t sum = 0;
  for (const auto& t : j["tiers"]) sum += t["annotations"].get<std::size_t>();
  EXPECT_EQ(sum, 514u);
}

TEST(DbtoolInspect, PoseJsonListsComponentsAndOneFrame) {
  const json j = run_json("inspect " + data("pose/mediapipe.pose") + " --json --frame 169");
  EXPECT_EQ(j["format"], "pose");
  EXPECT_EQ(j["version"], 0.1);
  EXPECT_EQ(j["fps"], 24.0);
  EXPECT_EQ(j["frames"], 170);
  EXPECT_EQ(j["people"], 1);
  EXPECT_EQ(j["points"], 178);
  EXPECT_EQ(j["width"], 1250);
  ASSERT_EQ(j["components"].size(), 4u);
  EXPECT_EQ(j["components"][3]["name"], "RIGHT_HAND_LANDMARKS");
  EXPECT_EQ(j["components"][3]["points"], 21);
  EXPECT_EQ(j["components"][3]["point_names"][0], "WRIST");
  // The last point of the last frame: stored as 625 under confidence 0 (pose-format masks it).
  const json& last = j["components"][3]["frame_points"][0][20];
  EXPECT_EQ(last, json::array({625.0, 625.0, 625.0, 0.0}));
  EXPECT_EQ(run("inspect " + data("pose/mediapipe.pose") + " --frame 170").status, 2);
  EXPECT_EQ(run("inspect " + data("bvh/pirouette.bvh") + " --frame 0").status, 2);
}

TEST(DbtoolInspect, BadInputNamesTheFileAndFailsWithStatus1) {
  EXPECT_EQ(run("inspect " + data("bvh/missing_brace.bvh")).status, 1);
  EXPECT_EQ(run("inspect /nonexistent.bvh").status, 1);
  EXPECT_EQ(run("inspect " + data("eaf/childproject.LICENSE")).status, 2);
  EXPECT_EQ(run("nosuchcommand").status, 2);
}

TEST_F(Workdir, PackInfoQueryVerifyExport) {
  const std::string manifest = data("corpus/corpus.toml");
  const std::string pack = path("tiny.scpk");
  ASSERT_EQ(run("pack " + manifest + " -o " + pack + " --fragment-frames 32").status, 0);

  const json info = run_json("info " + pack + " --json");
  EXPECT_EQ(info["format_version"], 2);
  EXPECT_EQ(info["page_size"], 4096);
  EXPECT_EQ(info["glosses"], 3);
  ASSERT_EQ(info["sequences"].size(), 2u);
  EXPECT_EQ(info["sequences"][0]["name"], "take01");
  EXPECT_EQ(info["sequences"][0]["frames"], 100);
  std::uint64_t packed = 0;
  for (const auto& s : info["sequences"])
    for (const auto& p : s["parts"])
      for (const auto& f : p["fragments"]) {
        EXPECT_EQ(f["offset"].get<std::uint64_t>() % 16, 0u);
        EXPECT_LE(f["frames"].get<int>(), 32);
        packed += f["size"].get<std::uint64_t>();
      }
  EXPECT_EQ(packed, info["packed_bytes"].get<std::uint64_t>());
  EXPECT_GT(info["raw_bytes"].get<std::uint64_t>(), packed);
  // The file is metadata, payload and padding; raw28 counts 28 bytes per frame and joint.
  EXPECT_EQ(info["metadata_bytes"].get<std::uint64_t>() + packed + info["padding_bytes"].get<std::uint64_t>(),
            info["file_bytes"].get<std::uint64_t>());
  EXPECT_EQ(info["raw28_bytes"].get<std::uint64_t>(),
            std::uint64_t{info["sequences"][0]["frames"].get<std::uint64_t>() +
                          info["sequences"][1]["frames"].get<std::uint64_t>()} *
                info["joints"].get<std::uint64_t>() * 28);
  EXPECT_GT(info["blocks"].get<int>(), 0);

  const json q = run_json("query " + pack + " --gloss BONJOUR --json");
  ASSERT_EQ(q["results"].size(), 2u);
  EXPECT_EQ(q["results"][0]["sequence"], "take01");
  EXPECT_EQ(q["results"][1]["sequence"], "take02");
  for (const auto& r : q["results"]) EXPECT_LT(r["frame_in"].get<int>(), r["frame_out"].get<int>());
  // A part filter that excludes the right hand removes the right-hand gloss.
  EXPECT_EQ(run_json("query " + pack + " --gloss BONJOUR --parts LeftUpper --json", 1)["results"].size(), 0u);
  EXPECT_EQ(run("query " + pack + " --gloss BONJOUR --parts Elbow").status, 2);

  const json v = run_json("verify " + pack + " --manifest " + manifest + " --json");
  EXPECT_EQ(v["ok"], true);
  EXPECT_EQ(v["errors"].size(), 0u);
  EXPECT_EQ(v["fragments_checked"], info["fragments"]);
  EXPECT_LE(v["max_position_error_mm"].get<double>(), 0.5);
  EXPECT_GT(v["max_position_error_mm"].get<double>(), 0.0);  // lossy: a zero would mean nothing was compared

  const std::string bvh = path("bonjour.bvh");
  ASSERT_EQ(run("export " + pack + " --gloss BONJOUR#1 -o " + bvh).status, 0);
  auto exported = signcom::import::read_bvh_file(bvh);
  ASSERT_TRUE(exported.has_value()) << exported.error().to_string();
  const int frames = q["results"][1]["frame_out"].get<int>() - q["results"][1]["frame_in"].get<int>();
  EXPECT_EQ(exported->motion.frame_count, static_cast<std::uint32_t>(frames));
  EXPECT_EQ(exported->motion.joint_count(), 17u);
  EXPECT_NEAR(exported->motion.frame_time, 0.01, 1e-9);
  EXPECT_EQ(run("export " + pack + " --gloss BONJOUR#2 -o " + bvh).status, 1);
  EXPECT_EQ(run("export " + pack + " --motion 999 -o " + bvh).status, 1);
}

TEST_F(Workdir, FailedPackLeavesTheExistingPackAndNoTemporaryFile) {
  const std::string pack = path("tiny.scpk");
  ASSERT_EQ(run("pack " + data("corpus/corpus.toml") + " -o " + pack).status, 0);
  const std::string before = read_all(pack);
  // A manifest whose take's BVH is missing fails after the output path is known.
  std::ofstream(path("bad.toml")) << read_all(data("corpus/corpus.toml"));
  {
    std::string text = read_all(path("bad.toml"));
    text.replace(text.find("take01.bvh"), 10, "missing.bvh");
    std::ofstream(path("bad.toml"), std::ios::trunc) << text;
  }
  EXPECT_EQ(run("pack " + path("bad.toml") + " -o " + pack).status, 1);
  EXPECT_EQ(read_all(pack), before);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 2u);  // tiny.scpk and bad.toml: no temporary left
}

TEST_F(Workdir, VerifyNamesADamagedFragment) {
  const std::string pack = path("tiny.scpk");
  ASSERT_EQ(run("pack " + data("corpus/corpus.toml") + " -o " + pack).status, 0);
  const json info = run_json("info " + pack + " --json");
  const auto& frag = info["sequences"][1]["parts"][0]["fragments"][0];
  std::string bytes = read_all(pack);
  bytes[frag["offset"].get<std::size_t>() + frag["size"].get<std::size_t>() / 2] ^= 0x10;
  std::ofstream(pack, std::ios::binary | std::ios::trunc) << bytes;
  const json v = run_json("verify " + pack + " --json", 1);
  EXPECT_EQ(v["ok"], false);
  // The fragments section's checksum fails, and the fragment itself is named.
  bool named = false;
  for (const auto& e : v["errors"])
    named |= e["code"] == "checksum" &&
             e["where"].get<std::string>().find("'take02' part LowerBody #0") != std::string::npos;
  EXPECT_TRUE(named) << v.dump();
}

// The bundled sample corpus: it packs, COCKTAIL has instances in several takes, every gloss of both
// stories is found, and the pack's error against the sources stays under the compression floor.
TEST_F(Workdir, SampleCorpusPacksAndHoldsBothStories) {
  const std::string src = SIGNCOM_SOURCE_DIR;
  const std::string pack = path("sample.scpk");
  ASSERT_EQ(run("pack " + src + "/assets/corpus/corpus.toml -o " + pack).status, 0);

  const json cocktail = run_json("query " + pack + " --gloss COCKTAIL --json");
  std::set<std::string> takes;
  for (const auto& r : cocktail["results"]) takes.insert(r["sequence"].get<std::string>());
  EXPECT_GE(cocktail["results"].size(), 2u);
  EXPECT_GE(takes.size(), 2u);

  for (const char* story : {"cocktail.txt", "dialogue.txt"}) {
    std::ifstream in(src + "/assets/stories/" + story);
    std::string line;
    std::size_t glosses = 0;
    while (std::getline(in, line)) {
      if (line.rfind("#", 0) == 0) continue;
      std::istringstream words(line);
      std::string w;
      while (words >> w) {
        w = w.substr(0, w.find('('));
        if (w.empty() || !std::isupper(static_cast<unsigned char>(w[0]))) continue;
        ++glosses;
        EXPECT_GE(run_json("query " + pack + " --gloss " + w + " --json")["results"].size(), 1u)
            << story << ": " << w;
      }
    }
    EXPECT_GT(glosses, 10u) << story;
  }

  const json info = run_json("info " + pack + " --json");
  // Default codec options: every joint and end site within 0.30 mm (docs/pack-format.md, "Rotation
  // precision"), at 14:1 or better against the packer's raw motion (float32 root position and
  // quaternions; 22:1 and more against raw28).
  EXPECT_GE(info["motion"]["compression_ratio"].get<double>(), 14.0);
  EXPECT_GE(info["raw28_motion_ratio"].get<double>(), 20.0);
  const json v = run_json("verify " + pack + " --manifest " + src + "/assets/corpus/corpus.toml --json");
  EXPECT_EQ(v["ok"], true);
  EXPECT_LE(v["max_position_error_mm"].get<double>(), 0.30);
}
