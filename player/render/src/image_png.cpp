// PNG in and out with libpng's simplified API; PSNR for golden-image comparisons.

#include <cmath>
#include <limits>
#include "signcom/core/strfmt.h"

#include <png.h>

#include "signcom/render/image.h"

namespace signcom::render {

Result<void> write_png(const std::filesystem::path& file, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() !=
          static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 4) {
    return fail(ErrorCode::bad_value, file.string(),
                strfmt("image {}x{} with {} bytes", image.width, image.height, image.rgba.size()));
  }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGBA;
  if (png_image_write_to_file(&png, file.c_str(), 0, image.rgba.data(), 0, nullptr) == 0) {
    return fail(ErrorCode::io, file.string(), strfmt("cannot write PNG: {}", png.message));
  }
  return {};
}

Result<Image> read_png(const std::filesystem::path& file) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&png, file.c_str()) == 0) {
    return fail(ErrorCode::io, file.string(), strfmt("cannot read PNG: {}", png.message));
  }
  png.format = PNG_FORMAT_RGBA;
  if (png.width == 0 || png.height == 0 || png.width > 16384 || png.height > 16384) {
    png_image_free(&png);
    return fail(ErrorCode::bad_value, file.string(), strfmt("PNG size {}x{}", png.width, png.height));
  }
  Image out;
  out.width = static_cast<int>(png.width);
  out.height = static_cast<int>(png.height);
  out.rgba.resize(PNG_IMAGE_SIZE(png));
  if (png_image_finish_read(&png, nullptr, out.rgba.data(), 0, nullptr) == 0) {
    return fail(ErrorCode::decode, file.string(), strfmt("PNG decode failed: {}", png.message));
  }
  return out;
}

Result<double> psnr(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size()) {
    return fail(ErrorCode::mismatch, "psnr",
                strfmt("{}x{} against {}x{}", a.width, a.height, b.width, b.height));
  }
  double se = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4) {
    for (std::size_t c = 0; c < 3; ++c) {
      const double d = static_cast<double>(a.rgba[i + c]) - static_cast<double>(b.rgba[i + c]);
      se += d * d;
      ++n;
    }
  }
  if (se == 0.0 || n == 0) return std::numeric_limits<double>::infinity();
  const double mse = se / static_cast<double>(n);
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

Result<Image> contact_sheet(std::span<const Image> frames, int columns, int gap, std::uint32_t gap_rgba) {
  if (frames.empty()) return fail(ErrorCode::bad_value, "contact sheet", "no frames");
  const int w = frames[0].width;
  const int h = frames[0].height;
  for (const Image& f : frames) {
    if (f.width != w || f.height != h ||
        f.rgba.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4) {
      return fail(ErrorCode::mismatch, "contact sheet",
                  strfmt("a {}x{} frame among {}x{} frames", f.width, f.height, w, h));
    }
  }
  const int n = static_cast<int>(frames.size());
  const int cols = columns <= 0 ? n : std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  gap = std::max(gap, 0);
  Image out;
  out.width = cols * w + (cols + 1) * gap;
  out.height = rows * h + (rows + 1) * gap;
  out.rgba.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 4);
  const std::uint8_t g[4] = {static_cast<std::uint8_t>(gap_rgba >> 24),
                             static_cast<std::uint8_t>(gap_rgba >> 16),
                             static_cast<std::uint8_t>(gap_rgba >> 8), static_cast<std::uint8_t>(gap_rgba)};
  for (std::size_t i = 0; i < out.rgba.size(); i += 4)
    std::copy(g, g + 4, out.rgba.begin() + static_cast<std::ptrdiff_t>(i));
  const std::size_t row = static_cast<std::size_t>(w) * 4;
  for (int k = 0; k < n; ++k) {
    const int x0 = gap + (k % cols) * (w + gap);
    const int y0 = gap + (k / cols) * (h + gap);
    for (int y = 0; y < h; ++y) {
      const auto* src = frames[static_cast<std::size_t>(k)].rgba.data() + static_cast<std::size_t>(y) * row;
      auto* dst = out.rgba.data() + (static_cast<std::size_t>(y0 + y) * static_cast<std::size_t>(out.width) +
                                     static_cast<std::size_t>(x0)) *
                                        4;
      std::copy(src, src + row, dst);
    }
  }
  return out;
}

}  // namespace signcom::render
