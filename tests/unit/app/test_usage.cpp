// signcom-player --help (usage()): what a first run needs (the pack, what to sign, where to show
// it) comes before the other options, the device, socket and probe ones last; the executable prints
// the same text and exits 0.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>
#include <string_view>

#include "signcom/app/options.h"

namespace signcom::app {
namespace {

// Where `flag` first appears as a flag (followed by a space, ']' or the end of a line).
std::size_t flag_at(std::string_view text, std::string_view flag) {
  for (std::size_t at = text.find(flag); at != std::string_view::npos; at = text.find(flag, at + 1)) {
    const std::size_t end = at + flag.size();
    if (end == text.size() || text[end] == ' ' || text[end] == ']' || text[end] == '\n') return at;
  }
  return std::string_view::npos;
}

constexpr std::array<std::string_view, 4> kFirst{"--pack", "--say", "--script", "--display"};
constexpr std::array<std::string_view, 12> kLater{"--fps",
                                                  "--size",
                                                  "--config",
                                                  "--stream-pool-mb",
                                                  "--watchdog-timeout",
                                                  "--socket",
                                                  "--socket-allow-uid",
                                                  "--probe-log",
                                                  "--marker-rect",
                                                  "--gpio-chip",
                                                  "--probe-camera",
                                                  "--self-view"};

TEST(Usage, FirstRunOptionsComeFirst) {
  const std::string_view u = usage();
  // The first block (up to the first empty line) explains the pack, what to sign and where to show
  // it, and names none of the other options.
  const std::size_t block_end = u.find("\n\n");
  ASSERT_NE(block_end, std::string_view::npos) << u;
  const std::string_view first = u.substr(0, block_end);
  for (std::string_view f : kFirst) EXPECT_NE(flag_at(first, f), std::string_view::npos) << f << "\n" << u;
  for (std::string_view f : kLater) {
    EXPECT_EQ(flag_at(first, f), std::string_view::npos) << f << " is in the first block\n" << u;
    EXPECT_NE(flag_at(u, f), std::string_view::npos) << f << " is missing\n" << u;
  }
  // The display names a newcomer chooses from, and where the default pack comes from.
  for (std::string_view w : {"none", "x11", "headless", "kms", "make demo"})
    EXPECT_NE(first.find(w), std::string_view::npos) << w << "\n" << u;
  EXPECT_LE(std::count(first.begin(), first.end(), '\n'), 15) << "the first block is short\n" << u;
  // The device options come after playing and rendering, the socket and probe options last.
  EXPECT_LT(flag_at(u, "--fps"), flag_at(u, "--stream-pool-mb"));
  EXPECT_LT(flag_at(u, "--out"), flag_at(u, "--stream-pool-mb"));
  EXPECT_LT(flag_at(u, "--stream-pool-mb"), flag_at(u, "--socket"));
  EXPECT_LT(flag_at(u, "--socket"), flag_at(u, "--probe-log"));
}

TEST(Usage, HelpPrintsItAndExitsZero) {
  for (const char* flag : {"--help", "-h"}) {
    const std::string cmd = std::string("\"") + SIGNCOM_PLAYER + "\" " + flag;
    FILE* p = ::popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    std::array<char, 4096> buf{};
    for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) out.append(buf.data(), n);
    const int rc = ::pclose(p);
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << flag;
    EXPECT_EQ(out, usage()) << flag;
  }
}

}  // namespace
}  // namespace signcom::app
