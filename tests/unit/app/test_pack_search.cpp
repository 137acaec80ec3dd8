// The pack signcom-player plays without --pack (signcom/app/pack_search.h): the installed default
// pack first, then build/demo/sample.scpk of the checkout above the executable or the working
// directory; when none is found, an error that lists the paths searched and says how to make one.
// The search on made-up trees, then the real executable copied into a made-up checkout.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../plan/plan_test_util.h"
#include "signcom/app/options.h"
#include "signcom/app/pack_search.h"

namespace signcom::app {
namespace {

namespace fs = std::filesystem;

void touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << "x";
}

// A fresh folder for one test under the system's temporary folder: the build tree lies inside a
// checkout, which the search would find.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("signcom_pack_search_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Removes this process's temporary folders after the last test.
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("signcom_pack_search_" + std::to_string(::getpid())), ec);
  }
};
[[maybe_unused]] const ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new TempCleanup);

// The two files that mark the project's source tree.
void make_checkout(const fs::path& root) {
  touch(root / "assets/corpus/corpus.toml");
  touch(root / "CMakePresets.json");
}

// root/src: a checkout with build/release/player/app/signcom-player; root/prefix: an install prefix.
struct Tree {
  fs::path root, src, exe, prefix;
  explicit Tree(const std::string& name)
      : root(fresh_dir(name)),
        src(root / "src"),
        exe(src / "build/release/player/app/signcom-player"),
        prefix(root / "prefix") {
    make_checkout(src);
  }
  PackSearchOrigin origin() const { return PackSearchOrigin{exe, root, prefix}; }
};

TEST(PackSearch, FindsTheCheckoutAboveAFolder) {
  const Tree t("checkout");
  EXPECT_EQ(find_checkout(t.exe.parent_path()), t.src);
  EXPECT_EQ(find_checkout(t.src), t.src);
  EXPECT_EQ(find_checkout(t.src / "docs/deeper"), t.src);  // need not exist
  EXPECT_TRUE(find_checkout(t.root).empty());
  EXPECT_TRUE(find_checkout(fs::path()).empty());
}

TEST(PackSearch, SearchesInstalledPacksFirstThenTheCheckouts) {
  const Tree t("order");
  const fs::path other = t.root / "other";
  make_checkout(other);
  const PackSearchOrigin o{t.exe, other / "sub", t.prefix};
  const std::vector<fs::path> want = {
      t.src / "build/release/player/share/signcom/default.scpk",
      t.prefix / "share/signcom/default.scpk",
      t.src / "build/demo/sample.scpk",
      other / "build/demo/sample.scpk",
  };
  EXPECT_EQ(default_pack_candidates(o), want);
  // Run from the executable's own checkout: that checkout is searched once.
  EXPECT_EQ(default_pack_candidates(PackSearchOrigin{t.exe, t.src, t.prefix}).size(), 3u);
  // An installed tree (bin/ next to share/) outside any checkout: the two installed paths only.
  const fs::path installed_exe = t.prefix / "bin/signcom-player";
  EXPECT_EQ(default_pack_candidates(PackSearchOrigin{installed_exe, t.root, t.prefix}),
            (std::vector<fs::path>{t.prefix / "share/signcom/default.scpk"}));
}

TEST(PackSearch, TheInstalledDefaultPackComesFirst) {
  const Tree t("installed");
  touch(t.prefix / "share/signcom/default.scpk");
  touch(t.src / "build/demo/sample.scpk");
  auto p = find_default_pack(t.origin());
  ASSERT_TRUE(p.has_value()) << p.error().to_string();
  EXPECT_EQ(*p, t.prefix / "share/signcom/default.scpk");
  // Next to the executable's bin/ beats the configured prefix.
  const fs::path exe = t.root / "opt/bin/signcom-player";
  touch(t.root / "opt/share/signcom/default.scpk");
  p = find_default_pack(PackSearchOrigin{exe, t.root, t.prefix});
  ASSERT_TRUE(p.has_value()) << p.error().to_string();
  EXPECT_EQ(*p, t.root / "opt/share/signcom/default.scpk");
}

TEST(PackSearch, TheDemoPackOfTheExecutablesCheckout) {
  const Tree t("above-exe");
  touch(t.src / "build/demo/sample.scpk");
  auto p = find_default_pack(t.origin());  // working directory outside any checkout
  ASSERT_TRUE(p.has_value()) << p.error().to_string();
  EXPECT_EQ(*p, t.src / "build/demo/sample.scpk");
}

TEST(PackSearch, TheDemoPackOfTheWorkingDirectorysCheckout) {
  const Tree t("cwd");
  touch(t.src / "build/demo/sample.scpk");
  const PackSearchOrigin o{t.root / "elsewhere/bin/signcom-player", t.src / "assets", t.prefix};
  auto p = find_default_pack(o);
  ASSERT_TRUE(p.has_value()) << p.error().to_string();
  EXPECT_EQ(*p, t.src / "build/demo/sample.scpk");
}

TEST(PackSearch, AFolderNamedLikeThePackIsNotAPack) {
  const Tree t("folder");
  fs::create_directories(t.src / "build/demo/sample.scpk");
  EXPECT_FALSE(find_default_pack(t.origin()).has_value());
}

TEST(PackSearch, NoneFoundListsThePathsAndHowToMakeOne) {
  const Tree t("none");
  auto p = find_default_pack(t.origin());
  ASSERT_FALSE(p.has_value());
  EXPECT_EQ(p.error().code, ErrorCode::not_found);
  EXPECT_EQ(p.error().where, "--pack");
  for (const fs::path& c : default_pack_candidates(t.origin()))
    EXPECT_NE(p.error().message.find(c.string()), std::string::npos) << c << "\n" << p.error().message;
  EXPECT_NE(p.error().message.find("make demo"), std::string::npos) << p.error().message;
  EXPECT_NE(p.error().message.find("--pack"), std::string::npos) << p.error().message;
  // Outside any checkout the message says that none was found.
  const PackSearchOrigin outside{t.root / "bin/signcom-player", t.root, t.prefix};
  p = find_default_pack(outside);
  ASSERT_FALSE(p.has_value());
  EXPECT_NE(p.error().message.find("no checkout was found"), std::string::npos) << p.error().message;
}

// --- the real executable, copied into a made-up checkout --------------------------------------

struct PlayerRun {
  int status = -1;
  std::string out;  // stdout and stderr
};

PlayerRun run_in(const fs::path& cwd, const fs::path& exe, const std::string& args) {
  const fs::path log = cwd / "player_output.txt";
  const std::string cmd =
      "cd \"" + cwd.string() + "\" && \"" + exe.string() + "\" " + args + " > \"" + log.string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  PlayerRun r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream f(log);
  std::stringstream s;
  s << f.rdbuf();
  r.out = s.str();
  return r;
}

TEST(PackSearch, ThePlayerFromACheckoutPlaysItsDemoPack) {
  const fs::path sample = test::sample_pack_path();
  if (sample.empty()) GTEST_SKIP() << "assets/corpus or signcom-dbtool missing";
  const Tree t("player");
  fs::create_directories(t.exe.parent_path());
  fs::copy_file(SIGNCOM_PLAYER, t.exe, fs::copy_options::overwrite_existing);
  const fs::path work = t.root / "work";  // outside the checkout
  fs::create_directories(work);
  // The copy's configured prefix is this build's; where that holds a pack it is played first.
  const fs::path installed = fs::path(SIGNCOM_INSTALL_PREFIX) / "share/signcom/default.scpk";
  if (!fs::exists(installed)) {
    const PlayerRun missing = run_in(work, t.exe, "--say MOI --display none --duration 0.2");
    EXPECT_EQ(missing.status, 1) << missing.out;
    const std::string demo_pack = (t.src / "build/demo/sample.scpk").string();
    EXPECT_NE(missing.out.find(demo_pack), std::string::npos) << missing.out;
    EXPECT_NE(missing.out.find("make demo"), std::string::npos) << missing.out;
  }
  fs::create_directories(t.src / "build/demo");
  fs::copy_file(sample, t.src / "build/demo/sample.scpk", fs::copy_options::overwrite_existing);
  const PlayerRun played = run_in(work, t.exe, "--say \"MOI AMI\" --display none --duration 0.5");
  EXPECT_EQ(played.status, 0) << played.out;
  EXPECT_NE(played.out.find(" frames, 0 underruns"), std::string::npos) << played.out;
}

}  // namespace
}  // namespace signcom::app
