// YUV4MPEG2 output: 4:2:0 with chroma averaged over each 2x2 block (JPEG siting), BT.601
// limited range: Y = 16 + (65.481 R + 128.553 G + 24.966 B), Cb/Cr = 128 + ... on R, G, B in [0, 1].

#include <cmath>
#include <utility>
#include "signcom/core/strfmt.h"

#include "signcom/render/image.h"

namespace signcom::render {
namespace {

std::uint8_t clamp_byte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::fmin(std::fmax(v, 0.0f), 255.0f)));
}

}  // namespace

void rgb_to_ycbcr601(std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t& y, std::uint8_t& cb,
                     std::uint8_t& cr) {
  const float R = r / 255.0f;
  const float G = g / 255.0f;
  const float B = b / 255.0f;
  y = clamp_byte(16.0f + 65.481f * R + 128.553f * G + 24.966f * B);
  cb = clamp_byte(128.0f - 37.797f * R - 74.203f * G + 112.0f * B);
  cr = clamp_byte(128.0f + 112.0f * R - 93.786f * G - 18.214f * B);
}

Y4mWriter::~Y4mWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

Y4mWriter::Y4mWriter(Y4mWriter&& o) noexcept
    : file_(std::exchange(o.file_, nullptr)),
      width_(o.width_),
      height_(o.height_),
      frames_(o.frames_),
      planes_(std::move(o.planes_)),
      path_(std::move(o.path_)) {}

Y4mWriter& Y4mWriter::operator=(Y4mWriter&& o) noexcept {
  if (this != &o) {
    if (file_ != nullptr) std::fclose(file_);
    file_ = std::exchange(o.file_, nullptr);
    width_ = o.width_;
    height_ = o.height_;
    frames_ = o.frames_;
    planes_ = std::move(o.planes_);
    path_ = std::move(o.path_);
  }
  return *this;
}

Result<Y4mWriter> Y4mWriter::open(const std::filesystem::path& file, int width, int height, int fps_num,
                                  int fps_den) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0 || fps_num <= 0 || fps_den <= 0) {
    return fail(ErrorCode::bad_value, file.string(),
                strfmt("y4m needs an even size and a positive rate, got {}x{} at {}/{}", width, height,
                       fps_num, fps_den));
  }
  Y4mWriter w;
  w.file_ = std::fopen(file.c_str(), "wb");
  if (w.file_ == nullptr) return fail(ErrorCode::io, file.string(), "cannot open for writing");
  w.width_ = width;
  w.height_ = height;
  w.path_ = file;
  const std::size_t luma = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  w.planes_.resize(luma + luma / 2);
  const std::string header =
      strfmt("YUV4MPEG2 W{} H{} F{}:{} Ip A1:1 C420jpeg\n", width, height, fps_num, fps_den);
  if (std::fwrite(header.data(), 1, header.size(), w.file_) != header.size()) {
    return fail(ErrorCode::io, file.string(), "write of the stream header failed");
  }
  return w;
}

Result<void> Y4mWriter::write(const Image& frame) {
  if (file_ == nullptr) return fail(ErrorCode::io, path_.string(), "the stream is closed");
  if (frame.width != width_ || frame.height != height_ ||
      frame.rgba.size() != static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 4) {
    return fail(ErrorCode::mismatch, path_.string(),
                strfmt("frame {}x{} in a {}x{} stream", frame.width, frame.height, width_, height_));
  }
  const std::size_t w = static_cast<std::size_t>(width_);
  const std::size_t h = static_cast<std::size_t>(height_);
  std::uint8_t* Y = planes_.data();
  std::uint8_t* U = Y + w * h;
  std::uint8_t* V = U + (w / 2) * (h / 2);
  for (std::size_t y = 0; y < h; y += 2) {
    for (std::size_t x = 0; x < w; x += 2) {
      float cb_sum = 0.0f;
      float cr_sum = 0.0f;
      for (std::size_t dy = 0; dy < 2; ++dy) {
        for (std::size_t dx = 0; dx < 2; ++dx) {
          const std::uint8_t* p = &frame.rgba[((y + dy) * w + x + dx) * 4];
          std::uint8_t yy, cb, cr;
          rgb_to_ycbcr601(p[0], p[1], p[2], yy, cb, cr);
          Y[(y + dy) * w + x + dx] = yy;
          cb_sum += cb;
          cr_sum += cr;
        }
      }
      U[(y / 2) * (w / 2) + x / 2] = clamp_byte(cb_sum * 0.25f);
      V[(y / 2) * (w / 2) + x / 2] = clamp_byte(cr_sum * 0.25f);
    }
  }
  static constexpr char kFrame[] = "FRAME\n";
  if (std::fwrite(kFrame, 1, 6, file_) != 6 ||
      std::fwrite(planes_.data(), 1, planes_.size(), file_) != planes_.size()) {
    return fail(ErrorCode::io, path_.string(), strfmt("write of frame {} failed", frames_));
  }
  ++frames_;
  return {};
}

Result<void> Y4mWriter::close() {
  if (file_ == nullptr) return {};
  const int rc = std::fclose(std::exchange(file_, nullptr));
  if (rc != 0) return fail(ErrorCode::io, path_.string(), "close failed");
  return {};
}

}  // namespace signcom::render
