#pragma once
// Passes drawn over the avatar once Renderer::submit has resolved it into the target framebuffer:
// the latency probe's marker patch and the self-view panel (the user's camera, mirrored). Each pass
// owns its GL objects; the GL context must be current for every call, and a pass must be destroyed
// while the context exists. draw() allocates nothing.

#include <cstdint>
#include <span>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::render {

// A rectangle in pixels, top-left origin (rows counted from the top of the picture).
struct PixelRect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
};

class OverlayPass {
 public:
  virtual ~OverlayPass() = default;
  // Draws over framebuffer `target` of `width` x `height` pixels and leaves `target` bound.
  virtual void draw(unsigned target, int width, int height) = 0;
};

// The latency probe's patch (docs/latency.md): the rectangle cleared to white while lit, to black
// otherwise, so that a photodiode or a camera on it sees each transition. The part of the
// rectangle outside the target is not drawn.
class MarkerPatch final : public OverlayPass {
 public:
  explicit MarkerPatch(PixelRect rect) : rect_(rect) {}
  void set_lit(bool lit) { lit_ = lit; }
  bool lit() const { return lit_; }
  void draw(unsigned target, int width, int height) override;

 private:
  PixelRect rect_;
  bool lit_ = false;
};

// A camera's greyscale frames, mirrored left-right (as in a mirror) and upright, in the
// bottom-right corner of the target: kWidthDivisor-th of its width, the frame's aspect, kMargin
// pixels from the right and bottom edges. The panel shows the last frame uploaded and nothing
// before the first; it is skipped when it does not fit the target.
class SelfViewPanel final : public OverlayPass {
 public:
  static constexpr int kWidthDivisor = 4;
  static constexpr int kMargin = 8;
  static constexpr int kMaxFrameSide = 8192;

  // A panel for frames of `frame_width` x `frame_height` (1..kMaxFrameSide: bad_value otherwise).
  // ErrorCode::unsupported when the GL cannot make the frame's texture a framebuffer.
  static Result<SelfViewPanel> create(int frame_width, int frame_height);
  SelfViewPanel(SelfViewPanel&& other) noexcept;
  SelfViewPanel& operator=(SelfViewPanel&& other) noexcept;
  SelfViewPanel(const SelfViewPanel&) = delete;
  SelfViewPanel& operator=(const SelfViewPanel&) = delete;
  ~SelfViewPanel() override;

  int frame_width() const { return width_; }
  int frame_height() const { return height_; }
  bool has_frame() const { return have_frame_; }
  // One frame of 8-bit luma, rows top first, frame_width() x frame_height() bytes (asserted).
  void upload_luma(std::span<const std::uint8_t> luma);
  void draw(unsigned target, int width, int height) override;

 private:
  SelfViewPanel() = default;
  unsigned texture_ = 0;
  unsigned fbo_ = 0;
  int width_ = 0;
  int height_ = 0;
  bool have_frame_ = false;
  std::vector<std::uint8_t> rgba_;  // the frame expanded to RGBA, sized by create()
};

}  // namespace signcom::render
