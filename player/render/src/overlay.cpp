// Overlay passes over the rendered frame (see overlay.h).

#include "signcom/render/overlay.h"

#include <GLES3/gl3.h>

#include <algorithm>
#include <cassert>
#include <string>
#include <utility>

namespace signcom::render {

void MarkerPatch::draw(unsigned target, int width, int height) {
  const int x0 = std::clamp(rect_.x, 0, width), y0 = std::clamp(rect_.y, 0, height);
  const int x1 = std::clamp(rect_.x + rect_.width, 0, width);
  const int y1 = std::clamp(rect_.y + rect_.height, 0, height);
  glBindFramebuffer(GL_FRAMEBUFFER, target);
  if (x1 <= x0 || y1 <= y0) return;
  glEnable(GL_SCISSOR_TEST);
  glScissor(x0, height - y1, x1 - x0, y1 - y0);  // GL's origin is the bottom left
  const float v = lit_ ? 1.0f : 0.0f;
  glClearColor(v, v, v, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
}

Result<SelfViewPanel> SelfViewPanel::create(int frame_width, int frame_height) {
  if (frame_width <= 0 || frame_height <= 0 || frame_width > kMaxFrameSide || frame_height > kMaxFrameSide)
    return fail(ErrorCode::bad_value, "self-view panel",
                "frame size " + std::to_string(frame_width) + "x" + std::to_string(frame_height) +
                    ", expected 1.." + std::to_string(kMaxFrameSide) + " on each side");
  SelfViewPanel p;
  p.width_ = frame_width;
  p.height_ = frame_height;
  p.rgba_.assign(static_cast<std::size_t>(frame_width) * static_cast<std::size_t>(frame_height) * 4, 255);
  // Texture unit 3 is the renderer's normal-map unit: the upload leaves unit 0 active again.
  glActiveTexture(GL_TEXTURE3);
  glGenTextures(1, &p.texture_);
  glBindTexture(GL_TEXTURE_2D, p.texture_);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, frame_width, frame_height);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glGenFramebuffers(1, &p.fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, p.fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, p.texture_, 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glActiveTexture(GL_TEXTURE0);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    return fail(ErrorCode::unsupported, "self-view panel", "the camera texture's framebuffer is incomplete");
  return p;
}

SelfViewPanel::SelfViewPanel(SelfViewPanel&& o) noexcept
    : texture_(std::exchange(o.texture_, 0U)),
      fbo_(std::exchange(o.fbo_, 0U)),
      width_(o.width_),
      height_(o.height_),
      have_frame_(o.have_frame_),
      rgba_(std::move(o.rgba_)) {}

SelfViewPanel& SelfViewPanel::operator=(SelfViewPanel&& o) noexcept {
  if (this != &o) {
    SelfViewPanel gone(std::move(*this));
    texture_ = std::exchange(o.texture_, 0U);
    fbo_ = std::exchange(o.fbo_, 0U);
    width_ = o.width_;
    height_ = o.height_;
    have_frame_ = o.have_frame_;
    rgba_ = std::move(o.rgba_);
  }
  return *this;
}

SelfViewPanel::~SelfViewPanel() {
  if (fbo_ != 0) glDeleteFramebuffers(1, &fbo_);
  if (texture_ != 0) glDeleteTextures(1, &texture_);
}

void SelfViewPanel::upload_luma(std::span<const std::uint8_t> luma) {
  assert(luma.size() * 4 == rgba_.size());
  for (std::size_t i = 0; i < luma.size(); ++i) {
    std::uint8_t* p = rgba_.data() + 4 * i;
    p[0] = p[1] = p[2] = luma[i];
  }
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba_.data());
  glActiveTexture(GL_TEXTURE0);
  have_frame_ = true;
}

void SelfViewPanel::draw(unsigned target, int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, target);
  if (!have_frame_) return;
  const int pw = width / kWidthDivisor, ph = pw * height_ / width_;
  const int x0 = width - pw - kMargin, y0 = kMargin;  // GL: y from the bottom
  if (pw <= 0 || ph <= 0 || x0 < 0 || y0 + ph > height) return;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
  // The texture's row 0 is the image's top: reversing both source axes gives upright and mirrored.
  glBlitFramebuffer(width_, height_, 0, 0, x0, y0, x0 + pw, y0 + ph, GL_COLOR_BUFFER_BIT, GL_LINEAR);
  glBindFramebuffer(GL_FRAMEBUFFER, target);
}

}  // namespace signcom::render
