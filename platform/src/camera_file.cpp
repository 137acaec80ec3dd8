// Cameras without a device: YUV4MPEG2 files (their Y plane) and synthetic frames painted by a
// callback. Both stamp frames start + index * period (FrameClock::synthetic).

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <vector>

#include "signcom/platform/camera.h"

namespace signcom::platform {

std::string_view to_string(PixelFormat format) {
  switch (format) {
    case PixelFormat::yuyv:
      return "yuyv";
    case PixelFormat::mjpeg:
      return "mjpeg";
    case PixelFormat::gray:
      return "gray";
  }
  return "?";
}

std::string_view to_string(FrameClock clock) {
  switch (clock) {
    case FrameClock::monotonic:
      return "monotonic";
    case FrameClock::dequeue:
      return "dequeue";
    case FrameClock::synthetic:
      return "synthetic";
  }
  return "?";
}

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

bool parse_u32(std::string_view text, std::uint32_t& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc{} && end == text.data() + text.size();
}

class Y4mCamera final : public Camera {
 public:
  Y4mCamera(std::unique_ptr<std::FILE, FileCloser> file, std::string path, CameraFormat format,
            std::size_t chroma_bytes, std::int64_t start_ns)
      : file_(std::move(file)),
        path_(std::move(path)),
        format_(format),
        chroma_bytes_(chroma_bytes),
        start_ns_(start_ns),
        luma_(std::size_t{format.width} * format.height) {}

  CameraFormat format() const override { return format_; }

  Result<std::optional<LumaFrame>> capture(int) override {
    // Each frame is "FRAME[ params]\n" followed by the planes.
    char tag[6] = {};
    const std::size_t got = std::fread(tag, 1, 5, file_.get());
    if (got == 0 && std::feof(file_.get())) return std::optional<LumaFrame>{};
    if (got != 5 || std::memcmp(tag, "FRAME", 5) != 0) {
      return fail(ErrorCode::syntax, where(),
                  "expected \"FRAME\" at the start of frame " + std::to_string(index_));
    }
    int c = 0;
    std::size_t param_bytes = 0;
    while ((c = std::fgetc(file_.get())) != '\n') {
      if (c == EOF || ++param_bytes > 1024) {
        return fail(ErrorCode::truncated, where(),
                    "frame " + std::to_string(index_) + " header has no end of line");
      }
    }
    if (std::fread(luma_.data(), 1, luma_.size(), file_.get()) != luma_.size() ||
        (chroma_bytes_ > 0 && std::fseek(file_.get(), static_cast<long>(chroma_bytes_), SEEK_CUR) != 0)) {
      return fail(ErrorCode::truncated, where(),
                  "frame " + std::to_string(index_) + " ends before its planes do");
    }
    LumaFrame frame;
    frame.luma = luma_;
    frame.width = format_.width;
    frame.height = format_.height;
    frame.timestamp_ns = start_ns_ + static_cast<std::int64_t>(index_) * format_.frame_period_ns;
    frame.clock = FrameClock::synthetic;
    frame.sequence = index_++;
    return std::optional<LumaFrame>{frame};
  }

 private:
  std::string where() const { return path_ + "@byte " + std::to_string(std::ftell(file_.get())); }

  std::unique_ptr<std::FILE, FileCloser> file_;
  std::string path_;
  CameraFormat format_;
  std::size_t chroma_bytes_;
  std::int64_t start_ns_;
  std::uint32_t index_ = 0;
  std::vector<std::uint8_t> luma_;
};

class SyntheticCamera final : public Camera {
 public:
  explicit SyntheticCamera(SyntheticCameraConfig config)
      : config_(std::move(config)), luma_(std::size_t{config_.width} * config_.height) {
    format_.width = config_.width;
    format_.height = config_.height;
    format_.format = PixelFormat::gray;
    format_.bytes_per_line = config_.width;
    format_.frame_period_ns = config_.period_ns;
  }

  CameraFormat format() const override { return format_; }

  Result<std::optional<LumaFrame>> capture(int) override {
    if (config_.frames != 0 && index_ >= config_.frames) return std::optional<LumaFrame>{};
    LumaFrame frame;
    frame.timestamp_ns = config_.start_ns + static_cast<std::int64_t>(index_) * config_.period_ns;
    if (config_.paint) {
      config_.paint(frame.timestamp_ns, luma_);
    } else {
      std::fill(luma_.begin(), luma_.end(), std::uint8_t{0});
    }
    frame.luma = luma_;
    frame.width = config_.width;
    frame.height = config_.height;
    frame.clock = FrameClock::synthetic;
    frame.sequence = index_++;
    return std::optional<LumaFrame>{frame};
  }

 private:
  SyntheticCameraConfig config_;
  CameraFormat format_;
  std::uint32_t index_ = 0;
  std::vector<std::uint8_t> luma_;
};

}  // namespace

Result<std::unique_ptr<Camera>> open_y4m_camera(const std::string& path, std::int64_t start_ns) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) return fail(ErrorCode::io, path, std::string("cannot open: ") + std::strerror(errno));
  std::string header;
  for (int c = 0; (c = std::fgetc(file.get())) != '\n';) {
    if (c == EOF || header.size() > 1024) {
      return fail(ErrorCode::syntax, path + "@byte 0", "the YUV4MPEG2 header has no end of line");
    }
    header.push_back(static_cast<char>(c));
  }
  std::string_view rest = header;
  constexpr std::string_view kMagic = "YUV4MPEG2";
  if (!rest.starts_with(kMagic)) {
    return fail(ErrorCode::bad_magic, path + "@byte 0", "expected \"YUV4MPEG2\" at the start");
  }
  rest.remove_prefix(kMagic.size());
  CameraFormat format;
  format.format = PixelFormat::gray;
  std::string colorspace = "420jpeg";
  std::uint32_t fps_num = 0, fps_den = 0;
  while (!rest.empty()) {
    while (rest.starts_with(' ')) rest.remove_prefix(1);
    const std::size_t end = std::min(rest.find(' '), rest.size());
    const std::string_view token = rest.substr(0, end);
    rest.remove_prefix(end);
    if (token.empty()) continue;
    const std::string_view value = token.substr(1);
    bool ok = true;
    switch (token[0]) {
      case 'W':
        ok = parse_u32(value, format.width);
        break;
      case 'H':
        ok = parse_u32(value, format.height);
        break;
      case 'F': {
        const std::size_t colon = value.find(':');
        ok = colon != std::string_view::npos && parse_u32(value.substr(0, colon), fps_num) &&
             parse_u32(value.substr(colon + 1), fps_den) && fps_num > 0 && fps_den > 0;
        break;
      }
      case 'C':
        colorspace = std::string(value);
        break;
      default:
        break;  // I (interlacing), A (aspect), X (extensions) do not change the Y plane
    }
    if (!ok) return fail(ErrorCode::syntax, path + ":1", "bad header token \"" + std::string(token) + "\"");
  }
  if (format.width == 0 || format.height == 0 || format.width > 16384 || format.height > 16384) {
    return fail(ErrorCode::bad_value, path + ":1", "expected W and H in 1..16384");
  }
  if (fps_num == 0) return fail(ErrorCode::syntax, path + ":1", "expected an F<num>:<den> frame rate");
  const std::size_t w = format.width, h = format.height, cw = (w + 1) / 2, ch = (h + 1) / 2;
  std::size_t chroma = 0;
  if (colorspace.starts_with("420")) {
    chroma = 2 * cw * ch;
  } else if (colorspace == "422") {
    chroma = 2 * cw * h;
  } else if (colorspace == "444") {
    chroma = 2 * w * h;
  } else if (colorspace != "mono") {
    return fail(ErrorCode::unsupported, path + ":1",
                "colour space C" + colorspace + ", expected C420*, C422, C444 or Cmono");
  }
  format.bytes_per_line = format.width;
  format.buffers = 1;
  format.frame_period_ns = static_cast<std::int64_t>(fps_den) * 1'000'000'000 / fps_num;
  return std::unique_ptr<Camera>(
      std::make_unique<Y4mCamera>(std::move(file), path, format, chroma, start_ns));
}

std::unique_ptr<Camera> make_synthetic_camera(SyntheticCameraConfig config) {
  return std::make_unique<SyntheticCamera>(std::move(config));
}

}  // namespace signcom::platform
