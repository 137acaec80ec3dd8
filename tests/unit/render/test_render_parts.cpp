// The renderer's parts that need no GL: the camera's eased move (smoothstep, timing by frame
// times, a new timeline's times) and the frame captures (strip indices, the capture set, the
// snapshot that never came).

#include <filesystem>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "signcom/render/camera_ease.h"
#include "signcom/render/capture.h"
#include "signcom/render/image.h"

namespace signcom::render {
namespace {

const CameraView kFrom{glm::vec3(0.0f, 1.0f, 0.0f), 0.5f};
const CameraView kTo{glm::vec3(0.0f, 1.6f, 0.1f), 0.12f};

TEST(CameraEase, SmoothstepEndsAtRestAndIsSymmetric) {
  EXPECT_FLOAT_EQ(smoothstep01(-1.0f), 0.0f);
  EXPECT_FLOAT_EQ(smoothstep01(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(smoothstep01(0.5f), 0.5f);
  EXPECT_FLOAT_EQ(smoothstep01(1.0f), 1.0f);
  EXPECT_FLOAT_EQ(smoothstep01(2.0f), 1.0f);
  EXPECT_NEAR(smoothstep01(0.25f) + smoothstep01(0.75f), 1.0f, 1e-6f);
  EXPECT_LT(smoothstep01(0.01f), 0.01f);  // starts slower than linear
}

TEST(CameraEase, MovesOverItsDurationByFrameTimes) {
  CameraEase ease;
  EXPECT_DOUBLE_EQ(ease.duration(), kCameraEaseSeconds);
  EXPECT_FALSE(ease.advance(0.0));  // nothing to move
  ease.advance(0.5);
  ease.start(kFrom, kTo);
  // 0.1 s per frame: 0.25, 0.5, 0.75 of the way at 0.1, 0.2, 0.3 s, there at 0.4 s.
  float last = kFrom.half_height;
  for (int k = 1; k <= 3; ++k) {
    const auto v = ease.advance(0.5 + 0.1 * k);
    ASSERT_TRUE(v);
    const float s = smoothstep01(0.25f * static_cast<float>(k));
    EXPECT_NEAR(v->half_height, kFrom.half_height + s * (kTo.half_height - kFrom.half_height), 1e-5f);
    EXPECT_NEAR(v->centre.y, kFrom.centre.y + s * (kTo.centre.y - kFrom.centre.y), 1e-5f);
    EXPECT_LT(v->half_height, last);
    last = v->half_height;
    EXPECT_TRUE(ease.moving());
  }
  const auto end = ease.advance(0.9 + 1e-9);
  ASSERT_TRUE(end);
  EXPECT_EQ(end->centre, kTo.centre);
  EXPECT_EQ(end->half_height, kTo.half_height);
  EXPECT_FALSE(ease.moving());
  EXPECT_FALSE(ease.advance(1.0));
}

TEST(CameraEase, ANewTimelineCountsFromItsOrigin) {
  CameraEase ease;
  ease.advance(3.0);
  ease.start(kFrom, kTo);
  ease.advance(3.1);
  // The timeline restarts: its time 0 is the previous frame, so this frame is 0.1 s after it.
  ease.advance(0.1);
  EXPECT_NEAR(ease.elapsed(), 0.2, 1e-12);
}

TEST(CameraEase, StartsFromWhereTheCameraIsBeforeAnyFrame) {
  CameraEase ease;
  ease.start(kFrom, kTo);
  const auto first = ease.advance(7.0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->half_height, kFrom.half_height);  // the first frame shows `from`
}

TEST(FrameCapture, StripIndicesSpreadOverTheRun) {
  EXPECT_EQ(strip_indices(100, 1), (std::vector<std::uint64_t>{50}));
  EXPECT_EQ(strip_indices(100, 3), (std::vector<std::uint64_t>{0, 50, 99}));
  EXPECT_EQ(strip_indices(3, 8), (std::vector<std::uint64_t>{0, 1, 2}));
  EXPECT_EQ(strip_indices(61, 4), (std::vector<std::uint64_t>{0, 20, 40, 60}));
}

Image solid(int w, int h, std::uint8_t v) {
  Image img;
  img.width = w;
  img.height = h;
  img.rgba.assign(static_cast<std::size_t>(w) * h * 4, v);
  return img;
}

TEST(FrameCapture, SetTakesWhatEachWantsAndWritesOnFinish) {
  const auto dir = std::filesystem::path(SIGNCOM_BINARY_DIR);
  const auto strip = dir / "render_parts_strip.png";
  const auto snap = dir / "render_parts_snapshot.png";
  std::filesystem::remove(strip);
  std::filesystem::remove(snap);
  CaptureSet set;
  EXPECT_TRUE(set.empty());
  set.add(strip_capture(strip, 8, 6, 5, 3));  // frames 0, 2, 4
  set.add(snapshot_capture(snap, 8, 6, 3));
  EXPECT_FALSE(set.empty());
  std::vector<std::uint64_t> read;
  for (std::uint64_t k = 0; k < 5; ++k) {
    if (!set.wants(k)) continue;
    read.push_back(k);
    ASSERT_TRUE(set.take(k, solid(8, 6, static_cast<std::uint8_t>(40 * k))));
  }
  EXPECT_EQ(read, (std::vector<std::uint64_t>{0, 2, 3, 4}));
  ASSERT_TRUE(set.finish());
  auto sheet = read_png(strip);
  ASSERT_TRUE(sheet) << sheet.error().to_string();
  EXPECT_EQ(sheet->width, 3 * 8 + 4 * 2);  // a 2-pixel gap around and between the frames
  EXPECT_EQ(sheet->height, 6 + 2 * 2);
  EXPECT_EQ(sheet->rgba[(static_cast<std::size_t>(2) * sheet->width + 24) * 4], 160);  // frame 4, third
  auto shot = read_png(snap);
  ASSERT_TRUE(shot);
  EXPECT_EQ(shot->rgba[0], 120);
}

TEST(FrameCapture, SnapshotThatNeverCameFailsAndTheOthersStillFinish) {
  const auto strip = std::filesystem::path(SIGNCOM_BINARY_DIR) / "render_parts_strip_only.png";
  std::filesystem::remove(strip);
  CaptureSet set;
  set.add(snapshot_capture(std::filesystem::path(SIGNCOM_BINARY_DIR) / "render_parts_never.png", 4, 4, 9,
                           "--snapshot-at"));
  set.add(strip_capture(strip, 4, 4, 2, 1));
  ASSERT_TRUE(set.take(1, solid(4, 4, 9)));
  auto r = set.finish();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::bad_value);
  EXPECT_EQ(r.error().where, "--snapshot-at");
  EXPECT_TRUE(std::filesystem::exists(strip));
}

}  // namespace
}  // namespace signcom::render
