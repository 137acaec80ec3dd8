// The V4L2 capture backend: format negotiation (YUYV or MJPEG), mmap streaming buffers, and
// luminance out of each dequeued buffer (YUYV's Y bytes, or MJPEG decoded to grayscale by libjpeg).
// Buffer timestamps are trusted only when flagged V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC.

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <linux/videodev2.h>

// libjpeg's header needs size_t and FILE declared first.
#include <csetjmp>
#include <cstddef>
#include <cstdio>

#include <jpeglib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <vector>

#include "signcom/platform/camera.h"
#include "signcom/platform/clock.h"

namespace signcom::platform {
namespace {

constexpr std::uint32_t kMaxBuffers = 32;

int xioctl(int fd, unsigned long request, void* arg) {
  int r = 0;
  do {
    r = ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

std::string errno_text() {
  return std::strerror(errno);
}

std::string hex(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", value);
  return text;
}

std::uint32_t fourcc_of(PixelFormat format) {
  return format == PixelFormat::mjpeg ? V4L2_PIX_FMT_MJPEG : V4L2_PIX_FMT_YUYV;
}

std::string fourcc_text(std::uint32_t fourcc) {
  std::string text(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    text[static_cast<std::size_t>(i)] = (c >= 32 && c < 127) ? c : '?';
  }
  return text;
}

// libjpeg reports errors through error_exit, which must not return: it jumps back to decode_gray.
struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
};

[[noreturn]] void jpeg_error_exit(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<JpegError*>(cinfo->err);
  std::longjmp(err->jump, 1);
}

void jpeg_silent(j_common_ptr, int) {}

// jpeg_create_decompress reports an allocation failure through error_exit too.
bool create_decompressor(jpeg_decompress_struct* cinfo, JpegError* err) {
  cinfo->err = jpeg_std_error(&err->mgr);
  err->mgr.error_exit = jpeg_error_exit;
  err->mgr.emit_message = jpeg_silent;
  if (setjmp(err->jump) != 0) return false;
  jpeg_create_decompress(cinfo);
  return true;
}

// Decodes `jpeg` to grayscale into `out` (width x height). Returns false for a corrupt image or one
// of another size. Kept free of C++ objects with destructors because of longjmp.
bool decode_gray(jpeg_decompress_struct* cinfo, JpegError* err, const std::uint8_t* jpeg, std::size_t size,
                 std::uint8_t* out, std::uint32_t width, std::uint32_t height) {
  if (setjmp(err->jump) != 0) {
    jpeg_abort_decompress(cinfo);
    return false;
  }
  jpeg_mem_src(cinfo, jpeg, static_cast<unsigned long>(size));
  if (jpeg_read_header(cinfo, TRUE) != JPEG_HEADER_OK) {
    jpeg_abort_decompress(cinfo);
    return false;
  }
  cinfo->out_color_space = JCS_GRAYSCALE;
  cinfo->dct_method = JDCT_IFAST;
  jpeg_start_decompress(cinfo);
  if (cinfo->output_width != width || cinfo->output_height != height || cinfo->output_components != 1) {
    jpeg_abort_decompress(cinfo);
    return false;
  }
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPROW row = out + std::size_t{cinfo->output_scanline} * width;
    jpeg_read_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_decompress(cinfo);
  return true;
}

struct MappedBuffer {
  void* start = MAP_FAILED;
  std::size_t length = 0;
};

class V4l2Camera final : public Camera {
 public:
  explicit V4l2Camera(int fd, std::string device) : fd_(fd), device_(std::move(device)) {
    jpeg_ready_ = create_decompressor(&jpeg_, &jpeg_error_);
  }

  ~V4l2Camera() override {
    if (streaming_) {
      int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      xioctl(fd_, VIDIOC_STREAMOFF, &type);
    }
    for (std::uint32_t i = 0; i < buffer_count_; ++i) {
      if (buffers_[i].start != MAP_FAILED) munmap(buffers_[i].start, buffers_[i].length);
    }
    if (buffer_count_ > 0) {
      v4l2_requestbuffers req{};
      req.count = 0;
      req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      req.memory = V4L2_MEMORY_MMAP;
      xioctl(fd_, VIDIOC_REQBUFS, &req);
    }
    if (jpeg_ready_) jpeg_destroy_decompress(&jpeg_);
    close(fd_);
  }

  Result<void> start(const CameraConfig& config) {
    if (!jpeg_ready_) return fail(ErrorCode::io, device_, "libjpeg could not allocate its decompressor");
    if (auto r = check_caps(); !r) return r;
    auto chosen = choose_format(config.format);
    if (!chosen) return std::unexpected(chosen.error());
    if (auto r = set_format(config, *chosen); !r) return r;
    set_rate(config.fps);
    if (auto r = map_buffers(config.buffers); !r) return r;
    for (std::uint32_t i = 0; i < buffer_count_; ++i) {
      if (auto r = queue(i); !r) return r;
    }
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) {
      return fail(ErrorCode::io, device_, "VIDIOC_STREAMON failed: " + errno_text());
    }
    streaming_ = true;
    luma_.assign(std::size_t{format_.width} * format_.height, 0);
    return {};
  }

  CameraFormat format() const override { return format_; }

  Result<std::optional<LumaFrame>> capture(int timeout_ms) override {
    pollfd p{fd_, POLLIN, 0};
    const int ready = poll(&p, 1, timeout_ms);
    if (ready < 0 && errno != EINTR) return fail(ErrorCode::io, device_, "poll failed: " + errno_text());
    if (ready <= 0) return std::optional<LumaFrame>{};
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
      return fail(ErrorCode::io, device_, "the device reported an error (POLLERR/POLLHUP): unplugged?");
    }
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &buf) != 0) {
      if (errno == EAGAIN) return std::optional<LumaFrame>{};
      return fail(ErrorCode::io, device_, "VIDIOC_DQBUF failed: " + errno_text());
    }
    const std::int64_t dequeued_ns = monotonic_ns();
    if (buf.index >= buffer_count_) {
      return fail(ErrorCode::out_of_bounds, device_,
                  "VIDIOC_DQBUF returned buffer " + std::to_string(buf.index) + " of " +
                      std::to_string(buffer_count_));
    }
    LumaFrame frame;
    frame.width = format_.width;
    frame.height = format_.height;
    frame.sequence = buf.sequence;
    frame.dropped =
        have_sequence_ && buf.sequence > last_sequence_ + 1 ? buf.sequence - last_sequence_ - 1 : 0;
    have_sequence_ = true;
    last_sequence_ = buf.sequence;
    if ((buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
      frame.timestamp_ns =
          std::int64_t{buf.timestamp.tv_sec} * 1'000'000'000 + std::int64_t{buf.timestamp.tv_usec} * 1000;
      frame.clock = FrameClock::monotonic;
      frame.start_of_exposure = (buf.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
    } else {
      frame.timestamp_ns = dequeued_ns;
      frame.clock = FrameClock::dequeue;
    }
    const MappedBuffer& mapped = buffers_[buf.index];
    const std::size_t used = std::min<std::size_t>(buf.bytesused, mapped.length);
    frame.corrupt = (buf.flags & V4L2_BUF_FLAG_ERROR) != 0 ||
                    !to_luma(static_cast<const std::uint8_t*>(mapped.start), used);
    frame.luma = luma_;
    if (auto r = queue(buf.index); !r) return std::unexpected(r.error());
    return std::optional<LumaFrame>{frame};
  }

 private:
  Result<void> check_caps() {
    v4l2_capability cap{};
    if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) {
      return fail(ErrorCode::io, device_, "VIDIOC_QUERYCAP failed (not a V4L2 device?): " + errno_text());
    }
    const std::uint32_t caps =
        (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
    if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
      return fail(
          ErrorCode::unsupported, device_,
          "the device has no single-planar video capture with streaming I/O (caps " + hex(caps) + ")");
    }
    return {};
  }

  Result<PixelFormat> choose_format(PixelFormat preferred) {
    bool has_yuyv = false, has_mjpeg = false;
    std::string seen;
    for (std::uint32_t index = 0; index < 64; ++index) {
      v4l2_fmtdesc desc{};
      desc.index = index;
      desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      if (xioctl(fd_, VIDIOC_ENUM_FMT, &desc) != 0) break;  // EINVAL ends the list
      has_yuyv = has_yuyv || desc.pixelformat == V4L2_PIX_FMT_YUYV;
      has_mjpeg =
          has_mjpeg || desc.pixelformat == V4L2_PIX_FMT_MJPEG || desc.pixelformat == V4L2_PIX_FMT_JPEG;
      seen += (seen.empty() ? "" : ", ") + fourcc_text(desc.pixelformat);
    }
    const PixelFormat other = preferred == PixelFormat::mjpeg ? PixelFormat::yuyv : PixelFormat::mjpeg;
    auto has = [&](PixelFormat f) {
      return f == PixelFormat::mjpeg ? has_mjpeg : f == PixelFormat::yuyv && has_yuyv;
    };
    if (has(preferred)) return preferred;
    if (has(other)) return other;
    return fail(ErrorCode::unsupported, device_, "the device offers [" + seen + "], expected YUYV or MJPG");
  }

  Result<void> set_format(const CameraConfig& config, PixelFormat format) {
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = config.width;
    fmt.fmt.pix.height = config.height;
    fmt.fmt.pix.pixelformat = fourcc_of(format);
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(fd_, VIDIOC_S_FMT, &fmt) != 0) {
      return fail(ErrorCode::io, device_, "VIDIOC_S_FMT failed: " + errno_text());
    }
    const v4l2_pix_format& pix = fmt.fmt.pix;
    const bool mjpeg = pix.pixelformat == V4L2_PIX_FMT_MJPEG || pix.pixelformat == V4L2_PIX_FMT_JPEG;
    if (pix.pixelformat != V4L2_PIX_FMT_YUYV && !mjpeg) {
      return fail(ErrorCode::unsupported, device_,
                  "VIDIOC_S_FMT gave " + fourcc_text(pix.pixelformat) + ", expected " +
                      fourcc_text(fourcc_of(format)));
    }
    if (pix.width == 0 || pix.height == 0 || pix.width > 8192 || pix.height > 8192) {
      return fail(ErrorCode::bad_value, device_,
                  "VIDIOC_S_FMT gave " + std::to_string(pix.width) + "x" + std::to_string(pix.height) +
                      ", expected 1..8192 on each side");
    }
    if (!mjpeg && (pix.bytesperline < pix.width * 2 ||
                   std::size_t{pix.sizeimage} < std::size_t{pix.bytesperline} * pix.height)) {
      return fail(ErrorCode::bad_value, device_,
                  "YUYV line of " + std::to_string(pix.bytesperline) + " bytes and image of " +
                      std::to_string(pix.sizeimage) + " bytes are too small for " +
                      std::to_string(pix.width) + "x" + std::to_string(pix.height));
    }
    format_.width = pix.width;
    format_.height = pix.height;
    format_.format = mjpeg ? PixelFormat::mjpeg : PixelFormat::yuyv;
    format_.bytes_per_line = mjpeg ? 0 : pix.bytesperline;
    return {};
  }

  void set_rate(std::uint32_t fps) {
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (fps > 0) {
      parm.parm.capture.timeperframe = {1, fps};
      xioctl(fd_, VIDIOC_S_PARM, &parm);  // a driver without rate control keeps its own rate
    }
    parm = {};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.denominator > 0) {
      const v4l2_fract& t = parm.parm.capture.timeperframe;
      format_.frame_period_ns = std::int64_t{t.numerator} * 1'000'000'000 / t.denominator;
    }
  }

  Result<void> map_buffers(std::uint32_t wanted) {
    v4l2_requestbuffers req{};
    req.count = std::clamp<std::uint32_t>(wanted, 2, kMaxBuffers);
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0) {
      return fail(ErrorCode::io, device_, "VIDIOC_REQBUFS (mmap) failed: " + errno_text());
    }
    if (req.count < 2 || req.count > kMaxBuffers) {
      return fail(ErrorCode::bad_value, device_,
                  "VIDIOC_REQBUFS granted " + std::to_string(req.count) + " buffers, expected 2.." +
                      std::to_string(kMaxBuffers));
    }
    for (std::uint32_t i = 0; i < req.count; ++i) {
      v4l2_buffer buf{};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      buf.index = i;
      if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) != 0) {
        return fail(ErrorCode::io, device_,
                    "VIDIOC_QUERYBUF " + std::to_string(i) + " failed: " + errno_text());
      }
      if (format_.format == PixelFormat::yuyv &&
          buf.length < std::size_t{format_.bytes_per_line} * format_.height) {
        return fail(ErrorCode::bad_value, device_,
                    "buffer " + std::to_string(i) + " holds " + std::to_string(buf.length) +
                        " bytes, expected at least one YUYV image");
      }
      void* start = mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
      if (start == MAP_FAILED) {
        return fail(ErrorCode::io, device_,
                    "mmap of buffer " + std::to_string(i) + " failed: " + errno_text());
      }
      buffers_[i] = {start, buf.length};
      buffer_count_ = i + 1;
    }
    format_.buffers = buffer_count_;
    return {};
  }

  Result<void> queue(std::uint32_t index) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = index;
    if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) {
      return fail(ErrorCode::io, device_,
                  "VIDIOC_QBUF " + std::to_string(index) + " failed: " + errno_text());
    }
    return {};
  }

  bool to_luma(const std::uint8_t* data, std::size_t used) {
    const std::uint32_t w = format_.width, h = format_.height;
    if (format_.format == PixelFormat::mjpeg) {
      return used > 0 && decode_gray(&jpeg_, &jpeg_error_, data, used, luma_.data(), w, h);
    }
    const std::size_t bpl = format_.bytes_per_line;
    if (used < bpl * h) return false;
    for (std::uint32_t y = 0; y < h; ++y) {
      const std::uint8_t* row = data + bpl * y;
      std::uint8_t* out = luma_.data() + std::size_t{w} * y;
      for (std::uint32_t x = 0; x < w; ++x) out[x] = row[2 * x];  // Y0 U Y1 V
    }
    return true;
  }

  int fd_;
  std::string device_;
  CameraFormat format_;
  std::array<MappedBuffer, kMaxBuffers> buffers_{};
  std::uint32_t buffer_count_ = 0;
  bool streaming_ = false;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  std::vector<std::uint8_t> luma_;
  jpeg_decompress_struct jpeg_{};
  JpegError jpeg_error_{};
  bool jpeg_ready_ = false;
};

}  // namespace

Result<std::unique_ptr<Camera>> open_v4l2_camera(const CameraConfig& config) {
  const int fd = open(config.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail(ErrorCode::io, config.device, "cannot open the camera: " + errno_text());
  auto camera = std::make_unique<V4l2Camera>(fd, config.device);
  if (auto started = camera->start(config); !started) return std::unexpected(started.error());
  return std::unique_ptr<Camera>(std::move(camera));
}

}  // namespace signcom::platform
