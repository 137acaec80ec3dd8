#pragma once
// Frames out of the renderer: RGBA8 images, PNG files (libpng), y4m video (4:2:0, BT.601 limited
// range from sRGB-encoded RGB) and contact-sheet strips of several frames.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::render {

// 8-bit RGBA, rows top first, sRGB-encoded colour.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;
};

// Writes an 8-bit RGBA PNG. ErrorCode::io when the file cannot be written.
Result<void> write_png(const std::filesystem::path& file, const Image& image);
// Reads an 8-bit PNG (any colour type is expanded to RGBA). ErrorCode::io / decode.
Result<Image> read_png(const std::filesystem::path& file);

// Peak signal-to-noise ratio over R, G and B in dB (infinity when identical). Sizes must agree
// (ErrorCode::mismatch).
Result<double> psnr(const Image& a, const Image& b);

// A YUV4MPEG2 stream ("C420jpeg" chroma siting, BT.601 limited-range Y'CbCr). Width and height
// must be even. write() converts into a buffer allocated at open(): no allocation per frame.
class Y4mWriter {
 public:
  Y4mWriter() = default;
  ~Y4mWriter();
  Y4mWriter(const Y4mWriter&) = delete;
  Y4mWriter& operator=(const Y4mWriter&) = delete;
  Y4mWriter(Y4mWriter&&) noexcept;
  Y4mWriter& operator=(Y4mWriter&&) noexcept;

  static Result<Y4mWriter> open(const std::filesystem::path& file, int width, int height, int fps_num,
                                int fps_den);
  Result<void> write(const Image& frame);
  Result<void> close();
  std::uint64_t frames() const { return frames_; }

 private:
  std::FILE* file_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::uint64_t frames_ = 0;
  std::vector<std::uint8_t> planes_;
  std::filesystem::path path_;
};

// Joins two 4:2:0 YUV4MPEG2 streams of the same height and frame rate into one, `left` beside
// `right` (width = the sum), frame by frame; the shorter stream repeats its last frame until the
// longer ends. Streams are read a frame at a time. Errors: io (unreadable / unwritable), syntax
// (not a YUV4MPEG2 stream: the message names the file and the byte offset), mismatch (heights,
// rates or chroma differ; odd total width), bad_value (no frame).
Result<std::uint64_t> y4m_side_by_side(const std::filesystem::path& left, const std::filesystem::path& right,
                                       const std::filesystem::path& out);

// BT.601 limited-range conversion of one sRGB-encoded pixel (exposed for tests).
void rgb_to_ycbcr601(std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t& y, std::uint8_t& cb,
                     std::uint8_t& cr);

// A contact sheet: frames side by side in `columns` columns (0: all in one row), separated by
// `gap` pixels of `gap_rgba`. All frames must have the same size (ErrorCode::mismatch).
Result<Image> contact_sheet(std::span<const Image> frames, int columns = 0, int gap = 2,
                            std::uint32_t gap_rgba = 0xffffffffu);

}  // namespace signcom::render
