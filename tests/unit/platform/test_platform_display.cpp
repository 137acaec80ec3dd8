// Display registry, the headless backend's deterministic clock, and a real X11 window under Xvfb
// (skipped when Xvfb is not installed; scripts/install-deps.sh installs it).

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <GLES3/gl3.h>
#include <gtest/gtest.h>

#include "signcom/platform/display.h"

extern char** environ;

namespace signcom::platform {
namespace {

TEST(Display, ParsesKindsAndNamesTheAcceptedOnes) {
  EXPECT_EQ(*parse_display_kind("headless"), DisplayKind::headless);
  EXPECT_EQ(*parse_display_kind("x11"), DisplayKind::x11);
  EXPECT_EQ(*parse_display_kind("kms"), DisplayKind::kms);
  EXPECT_EQ(*parse_display_kind("none"), DisplayKind::none);
  auto bad = parse_display_kind("wayland");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::bad_value);
  EXPECT_NE(bad.error().message.find("headless"), std::string::npos);
  EXPECT_EQ(open_display(DisplayKind::none, {}).error().code, ErrorCode::unsupported);
  ASSERT_FALSE(built_displays().empty());
  EXPECT_EQ(built_displays()[0], DisplayKind::headless);
}

TEST(Display, HeadlessClockIsDeterministic) {
  DisplayOptions o;
  o.width = 64;
  o.height = 48;
  o.frame_rate = 50.0;
  auto d = open_display(DisplayKind::headless, o);
  if (!d) GTEST_SKIP() << d.error().to_string();
  EXPECT_EQ((*d)->width(), 64);
  EXPECT_NE((*d)->framebuffer(), 0u);
  EXPECT_GE((*d)->gl_info().max_samples, 0);
  EXPECT_FALSE((*d)->gl_info().renderer.empty());
  for (std::uint64_t i = 0; i < 4; ++i) {
    auto t = (*d)->present();
    ASSERT_TRUE(t);
    EXPECT_EQ(t->index, i);
    EXPECT_EQ(t->present_ns, static_cast<std::int64_t>(i) * 20000000);
    EXPECT_EQ(t->frames_behind, 0);
    EXPECT_EQ(t->stamped_index(), i);
    EXPECT_EQ(t->source, StampSource::frame_clock);
  }
  DisplayOptions bad = o;
  bad.width = 0;
  EXPECT_EQ(open_display(DisplayKind::headless, bad).error().code, ErrorCode::bad_value);
}

// Runs Xvfb on a free display number for the duration of a test.
class Xvfb {
 public:
  bool start() {
    const char* candidates[] = {"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"};
    const char* exe = nullptr;
    for (const char* c : candidates)
      if (std::filesystem::exists(c)) exe = c;
    if (exe == nullptr) return false;
    for (int n = 90 + static_cast<int>(getpid() % 50); n < 200; ++n) {
      if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(n)) ||
          std::filesystem::exists("/tmp/.X" + std::to_string(n) + "-lock")) {
        continue;
      }
      display_ = ":" + std::to_string(n);
      std::string d = display_;
      char* argv[] = {const_cast<char*>(exe),          d.data(),
                      const_cast<char*>("-screen"),    const_cast<char*>("0"),
                      const_cast<char*>("320x240x24"), const_cast<char*>("-nolisten"),
                      const_cast<char*>("tcp"),        nullptr};
      if (posix_spawn(&pid_, exe, nullptr, nullptr, argv, environ) != 0) return false;
      for (int i = 0; i < 100; ++i) {  // up to 10 s for the socket
        if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(n))) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      return false;
    }
    return false;
  }
  ~Xvfb() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

TEST(Display, X11WindowUnderXvfbRendersAndReadsBack) {
  Xvfb server;
  if (!server.start()) GTEST_SKIP() << "Xvfb is not installed or did not start";
  setenv("DISPLAY", server.display().c_str(), 1);
  DisplayOptions o;
  o.width = 96;
  o.height = 64;
  auto d = open_display(DisplayKind::x11, o);
  ASSERT_TRUE(d) << d.error().to_string();
  EXPECT_EQ((*d)->kind(), DisplayKind::x11);
  EXPECT_EQ((*d)->framebuffer(), 0u);
  for (int frame = 0; frame < 3; ++frame) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glClearColor(0.2f, 0.6f, 1.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, 0, 48, 64);  // left half red
    glClearColor(1.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    unsigned char px[2][4] = {};
    glReadPixels(10, 32, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px[0]);
    glReadPixels(80, 32, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px[1]);
    EXPECT_EQ(px[0][0], 255);
    EXPECT_EQ(px[0][2], 0);
    EXPECT_NEAR(px[1][1], 153, 1);
    EXPECT_EQ(px[1][2], 255);
    auto t = (*d)->present();
    ASSERT_TRUE(t) << t.error().to_string();
    EXPECT_EQ(t->index, static_cast<std::uint64_t>(frame));
    EXPECT_GT(t->present_ns, 0);
    EXPECT_EQ(t->frames_behind, 0);  // the stamp is the return of this frame's swap
    EXPECT_EQ(t->source, StampSource::swap);
  }
}

}  // namespace
}  // namespace signcom::platform
