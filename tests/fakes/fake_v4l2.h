#pragma once
// Control and counters of the fake V4L2 capture device (fake_v4l2.cpp, loaded with LD_PRELOAD).
// Tests find these functions with dlsym(RTLD_DEFAULT, ...): absent means the fake is not loaded.
// The fake models the V4L2 uAPI (linux/videodev2.h) for single-planar mmap capture, so the tests
// check OUR USE of that uAPI, not a driver.

#include <cstdint>

inline constexpr const char* kFakeV4l2Path = "/dev/video-signcom-fake";

// Paints the frame `sequence` as a luminance plane (width x height, rows packed).
using FakeV4l2PaintFn = void (*)(std::uint32_t sequence, std::uint8_t* luma, std::uint32_t width,
                                 std::uint32_t height);

struct FakeV4l2Config {
  bool offer_yuyv = true;
  bool offer_mjpeg = true;
  // The buffer timestamp flags (V4L2_BUF_FLAG_TIMESTAMP_* | V4L2_BUF_FLAG_TSTAMP_SRC_*); 0 means
  // MONOTONIC | SRC_EOF.
  std::uint32_t timestamp_flags = 0;
  std::uint32_t fps = 30;        // frame k is stamped STREAMON time + k / fps
  std::uint32_t skip_every = 0;  // every n-th sequence number is skipped (a dropped frame); 0: none
  int jpeg_quality = 90;
  FakeV4l2PaintFn paint = nullptr;  // nullptr: the default pattern (see fake_v4l2.cpp)
};

struct FakeV4l2Stats {
  std::uint64_t opens = 0;
  std::uint64_t ioctls = 0;
  std::uint64_t unknown_ioctls = 0;
  std::uint64_t errors = 0;
  std::uint64_t maps = 0;
  std::uint64_t unmaps = 0;
  std::uint64_t queued = 0;
  std::uint64_t dequeued = 0;
  std::uint64_t streamon = 0;
  std::uint64_t streamoff = 0;
  std::uint32_t last_pixelformat = 0;
  std::uint32_t buffers = 0;
};

extern "C" {
using FakeV4l2ConfigFn = FakeV4l2Config* (*)();
using FakeV4l2StatsFn = FakeV4l2Stats* (*)();
}
