// The rendering sink of signcom-player on the headless display (llvmpipe): `set camera` eases from
// one framing to the next over kCameraEaseSeconds and ends exactly on the new framing, an unknown
// preset is refused, FrameOutput::face_weights reach the morph targets, and the marker patch is
// lit and dark. Frames are read back from the sink's y4m output. Skips when no headless EGL
// display can be opened.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "signcom/app/options.h"
#include "signcom/app/render_sink.h"
#include "signcom/platform/display.h"
#include "signcom/render/camera_ease.h"

namespace signcom::app {
namespace {

constexpr int kW = 160;
constexpr int kH = 120;
constexpr double kFps = 30.0;

// The luma planes of a 4:2:0 y4m file, one per frame.
std::vector<std::vector<std::uint8_t>> read_y4m_luma(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::getline(in, line);  // stream header
  std::vector<std::vector<std::uint8_t>> frames;
  const std::size_t luma = static_cast<std::size_t>(kW) * kH;
  std::vector<char> buf(luma * 3 / 2);
  while (std::getline(in, line) && line.rfind("FRAME", 0) == 0) {
    if (!in.read(buf.data(), static_cast<std::streamsize>(buf.size()))) break;
    frames.emplace_back(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(luma));
  }
  return frames;
}

double mean_abs_diff(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
  return s / static_cast<double>(a.size());
}

class RenderSinkHeadless : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
    platform::DisplayOptions d;
    d.width = kW;
    d.height = kH;
    if (auto display = platform::open_display(platform::DisplayKind::headless, d); !display)
      GTEST_SKIP() << "no headless EGL display: " << display.error().to_string();
  }

  PlayerOptions options(const std::string& name) const {
    PlayerOptions o;
    o.display = "headless";
    o.width = kW;
    o.height = kH;
    o.fps = kFps;
    o.avatar = std::string(SIGNCOM_SOURCE_DIR) + "/assets/avatar/signer.glb";
    o.out_y4m = (std::filesystem::path(SIGNCOM_BINARY_DIR) / ("render_sink_" + name + ".y4m")).string();
    return o;
  }

  // Presents `frames` frames of the rest pose at times k / fps, calling `before(sink, k)` before
  // frame k, and returns the luma of every frame (empty after a failure).
  std::vector<std::vector<std::uint8_t>> run(const PlayerOptions& o, std::uint64_t frames,
                                             std::span<const std::string> face_names,
                                             const std::function<void(RenderSink&, FrameOutput&)>& before) {
    std::ostringstream log;
    auto sink = RenderSink::open(o, nullptr, face_names, frames, log);
    EXPECT_TRUE(sink) << sink.error().to_string();
    if (!sink) return {};
    for (std::uint64_t k = 0; k < frames; ++k) {
      FrameOutput f;
      f.index = k;
      f.time = static_cast<double>(k) / kFps;
      if (before) before(**sink, f);
      (*sink)->present(f);
    }
    auto done = (*sink)->finish();
    EXPECT_TRUE(done) << done.error().to_string();
    auto luma = read_y4m_luma(o.out_y4m);
    EXPECT_EQ(luma.size(), frames);
    return luma;
  }
};

TEST_F(RenderSinkHeadless, SetCameraEasesToTheNewFraming) {
  constexpr std::uint64_t kCall = 6;  // set_camera("face") just before frame 6
  std::vector<CameraAim> aims;
  const auto moving = run(options("ease"), 24, {}, [&](RenderSink& s, FrameOutput& f) {
    if (f.index > 0) aims.push_back(s.camera_aim());  // that of frame f.index - 1
    if (f.index == kCall) {
      ASSERT_TRUE(s.set_camera("face"));
    }
  });
  if (moving.empty()) return;
  CameraAim face_aim;
  PlayerOptions face = options("face");
  face.camera = "face";
  const auto still = run(face, 2, {}, [&](RenderSink& s, FrameOutput&) { face_aim = s.camera_aim(); });
  ASSERT_EQ(still.size(), 2u);
  const auto& start = moving[0];
  const auto& end = still[0];
  ASSERT_GT(mean_abs_diff(start, end), 5.0) << "the two framings must look different";
  ASSERT_LT(face_aim.half_height, aims[0].half_height) << "the face framing shows less than the upper body";

  // Before the call the camera stays; the frame after it is one period into the move, which
  // follows the smoothstep over kCameraEaseSeconds (12 periods at 30 fps) and ends exactly on the
  // face framing, in the picture as in the aim.
  const auto periods = static_cast<std::uint64_t>(std::lround(render::kCameraEaseSeconds * kFps));
  for (std::uint64_t k = 1; k < kCall; ++k) EXPECT_EQ(moving[k], start) << "frame " << k;
  const CameraAim from = aims[0];
  for (std::uint64_t k = kCall; k < aims.size(); ++k) {
    const double s = static_cast<double>(k - (kCall - 1)) / static_cast<double>(periods);
    const auto expected = static_cast<float>(render::smoothstep01(static_cast<float>(s)));
    const float want = from.half_height + expected * (face_aim.half_height - from.half_height);
    EXPECT_NEAR(aims[k].half_height, want, 1e-4f) << "frame " << k;
    EXPECT_NEAR(aims[k].centre.y, from.centre.y + expected * (face_aim.centre.y - from.centre.y), 1e-4f)
        << "frame " << k;
    if (s < 1.0) {
      EXPECT_LT(aims[k].half_height, aims[k - 1].half_height) << "frame " << k << " did not move";
      EXPECT_NE(moving[k], end) << "frame " << k << " showed the new framing before the move ended";
    }
  }
  const std::uint64_t landed = kCall - 1 + periods + 1;  // one more period for the summed times' rounding
  for (std::uint64_t k = landed; k < moving.size(); ++k) EXPECT_EQ(moving[k], end) << "frame " << k;
  EXPECT_EQ(aims.back().half_height, face_aim.half_height);
  EXPECT_EQ(aims.back().centre, face_aim.centre);
}

TEST_F(RenderSinkHeadless, UnknownCameraPresetIsRefusedAndTheCameraStays) {
  const auto frames = run(options("unknown"), 4, {}, [&](RenderSink& s, FrameOutput& f) {
    if (f.index != 2) return;
    auto r = s.set_camera("closeup");
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::not_found);
    EXPECT_NE(r.error().message.find("'closeup'"), std::string::npos) << r.error().message;
  });
  if (frames.empty()) return;
  EXPECT_EQ(frames[3], frames[0]);
}

TEST_F(RenderSinkHeadless, FaceWeightsFromTheFrameReachTheMorphTargets) {
  const std::vector<std::string> names{"jawOpen", "eyeBlinkLeft", "eyeBlinkRight"};
  const std::vector<float> open{1.0f, 1.0f, 1.0f};
  PlayerOptions o = options("face_weights");
  o.camera = "face";
  const auto frames = run(o, 2, names, [&](RenderSink&, FrameOutput& f) {
    if (f.index == 1) f.face_weights = open;
  });
  if (frames.empty()) return;
  EXPECT_GT(mean_abs_diff(frames[0], frames[1]), 0.5) << "the jaw and the eyelids did not move";
}

TEST_F(RenderSinkHeadless, MarkerPatchIsLitAndDark) {
  PlayerOptions o = options("marker");
  o.probe_log = "unused";  // the sink draws the patch whenever the probe is on
  o.marker_rect = {4, 6, 20, 10};
  const auto frames = run(o, 3, {}, [&](RenderSink&, FrameOutput& f) { f.marker = f.index == 1; });
  if (frames.empty()) return;
  auto at = [&](std::uint64_t k, int x, int y) { return frames[k][static_cast<std::size_t>(y) * kW + x]; };
  EXPECT_EQ(at(0, 10, 10), 16);   // black: BT.601 limited-range Y
  EXPECT_EQ(at(1, 10, 10), 235);  // white
  EXPECT_EQ(at(2, 23, 15), 16);
  EXPECT_NE(at(1, 30, 10), 235);  // outside the rectangle: the background
}

}  // namespace
}  // namespace signcom::app
