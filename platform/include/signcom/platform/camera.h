#pragma once
// Cameras for latency measurement (a camera watching the screen detects the marker flash) and a
// self-view panel. Frames come out as a luminance plane with a CLOCK_MONOTONIC timestamp.
//
//   v4l2       V4L2 capture, mmap streaming, YUYV or MJPEG (decoded to luminance with libjpeg),
//              src/camera_v4l2.cpp
//   y4m        frames of a YUV4MPEG2 file (its Y plane), timestamps start + index * period,
//              src/camera_file.cpp
//   synthetic  frames painted by a callback at a fixed period, src/camera_file.cpp
//
// A V4L2 buffer's timestamp is used only when its flags say V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
// otherwise (COPY or UNKNOWN) the frame is stamped with the dequeue time and `clock` says so.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "signcom/core/error.h"

namespace signcom::platform {

enum class PixelFormat : std::uint8_t { yuyv, mjpeg, gray };

std::string_view to_string(PixelFormat format);

// Where a frame's timestamp comes from.
enum class FrameClock : std::uint8_t {
  monotonic,  // the driver's buffer timestamp on CLOCK_MONOTONIC (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC)
  dequeue,    // the driver's clock was COPY or UNKNOWN: CLOCK_MONOTONIC at VIDIOC_DQBUF instead
  synthetic,  // start + index * period (files and synthetic frames)
};

std::string_view to_string(FrameClock clock);

struct CameraConfig {
  std::string device = "/dev/video0";
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  PixelFormat format = PixelFormat::yuyv;  // tried first; the other of YUYV/MJPEG is tried next
  std::uint32_t buffers = 4;               // mmap buffers requested (the driver may grant more)
  std::uint32_t fps = 0;                   // requested with VIDIOC_S_PARM; 0: the driver's default
};

// What was negotiated.
struct CameraFormat {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  PixelFormat format = PixelFormat::gray;
  std::uint32_t bytes_per_line = 0;  // of the raw buffer (0 for compressed formats)
  std::uint32_t buffers = 0;
  std::int64_t frame_period_ns = 0;  // from the driver's time per frame; 0: unknown
};

// One captured frame. `luma` is width x height bytes, rows packed, owned by the camera and valid
// until the next capture() call.
struct LumaFrame {
  std::span<const std::uint8_t> luma;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::int64_t timestamp_ns = 0;  // CLOCK_MONOTONIC
  FrameClock clock = FrameClock::synthetic;
  bool start_of_exposure = false;  // the stamp marks the start of exposure (else the end of frame)
  std::uint32_t sequence = 0;      // the driver's frame counter
  std::uint32_t dropped = 0;       // frames missing since the previous capture (sequence gaps)
  bool corrupt = false;            // the driver flagged the buffer (V4L2_BUF_FLAG_ERROR)
};

class Camera {
 public:
  virtual ~Camera() = default;
  Camera() = default;
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  virtual CameraFormat format() const = 0;
  // Waits up to `timeout_ms` (-1: forever) for the next frame. std::nullopt: none came in time, or
  // a file camera is at its end. No allocation after open (MJPEG decoding uses libjpeg's pools).
  virtual Result<std::optional<LumaFrame>> capture(int timeout_ms) = 0;
};

// Opens and starts streaming (ErrorCode::io for a missing device or a refused ioctl,
// ErrorCode::unsupported for a device that captures neither YUYV nor MJPEG, or a build without V4L2).
Result<std::unique_ptr<Camera>> open_v4l2_camera(const CameraConfig& config);

// Frames of a YUV4MPEG2 file: its Y plane (C420*, C422, C444 and mono are read), stamped
// start_ns + index * period (the period from the F header). ErrorCode::syntax for a bad header.
Result<std::unique_ptr<Camera>> open_y4m_camera(const std::string& path, std::int64_t start_ns);

// Paints `luma` (width x height) for the frame at `timestamp_ns`.
using PaintLuma = std::function<void(std::int64_t timestamp_ns, std::span<std::uint8_t> luma)>;

struct SyntheticCameraConfig {
  std::uint32_t width = 64;
  std::uint32_t height = 48;
  std::int64_t start_ns = 0;
  std::int64_t period_ns = 33'333'333;
  std::uint32_t frames = 0;  // 0: endless
  PaintLuma paint;           // empty: black frames
};

std::unique_ptr<Camera> make_synthetic_camera(SyntheticCameraConfig config);

}  // namespace signcom::platform
