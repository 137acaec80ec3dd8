#pragma once
// A tiny RGB rasteriser for report figures: filled rectangles, lines along the axes, and text in a
// built-in 5x7 bitmap font (upper case, digits and a little punctuation), written as PNG by libpng.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::latency {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

class Canvas {
 public:
  Canvas(int width, int height, Rgb background);

  int width() const { return width_; }
  int height() const { return height_; }
  // Fills [x0, x1) x [y0, y1), clipped to the canvas.
  void fill_rect(int x0, int y0, int x1, int y1, Rgb color);
  // Draws `text` with its top-left corner at (x, y), each font pixel `scale` x `scale`; lower case is
  // drawn as upper case, characters without a glyph as a space. Returns the x after the text.
  int draw_text(int x, int y, std::string_view text, int scale, Rgb color);
  static int text_width(std::string_view text, int scale) {
    return static_cast<int>(text.size()) * 6 * scale;
  }
  Rgb pixel(int x, int y) const;

  Result<void> write_png(const std::string& path) const;

 private:
  int width_;
  int height_;
  std::vector<std::uint8_t> rgb_;
};

}  // namespace signcom::latency
