// Frame captures: y4m, contact sheet, snapshot (see capture.h).

#include "signcom/render/capture.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

namespace signcom::render {
namespace {

Image blank(int width, int height) {
  Image img;
  img.width = width;
  img.height = height;
  img.rgba.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4, 0);
  return img;
}

class Y4mCapture final : public FrameCapture {
 public:
  explicit Y4mCapture(Y4mWriter writer) : writer_(std::move(writer)) {}
  bool wants(std::uint64_t) const override { return true; }
  Result<void> take(std::uint64_t, const Image& frame) override { return writer_.write(frame); }
  Result<void> finish() override { return writer_.close(); }

 private:
  Y4mWriter writer_;
};

class StripCapture final : public FrameCapture {
 public:
  StripCapture(std::filesystem::path file, int width, int height, std::vector<std::uint64_t> indices)
      : file_(std::move(file)),
        indices_(std::move(indices)),
        frames_(indices_.size(), blank(width, height)) {}

  bool wants(std::uint64_t index) const override {
    return next_ < indices_.size() && indices_[next_] == index;
  }

  Result<void> take([[maybe_unused]] std::uint64_t index, const Image& frame) override {
    assert(wants(index) && frame.rgba.size() == frames_[next_].rgba.size());
    std::copy(frame.rgba.begin(), frame.rgba.end(), frames_[next_++].rgba.begin());
    return {};
  }

  Result<void> finish() override {
    const int columns = frames_.size() <= 8 ? 0 : 8;
    auto sheet = contact_sheet(frames_, columns, 2, 0xffffffffu);
    if (!sheet) return std::unexpected(sheet.error());
    return write_png(file_, *sheet);
  }

 private:
  std::filesystem::path file_;
  std::vector<std::uint64_t> indices_;
  std::vector<Image> frames_;
  std::size_t next_ = 0;  // the next index of indices_ to come
};

class SnapshotCapture final : public FrameCapture {
 public:
  SnapshotCapture(std::filesystem::path file, int width, int height, std::uint64_t index, std::string what)
      : file_(std::move(file)), index_(index), what_(std::move(what)), frame_(blank(width, height)) {}

  bool wants(std::uint64_t index) const override { return index == index_; }

  Result<void> take([[maybe_unused]] std::uint64_t index, const Image& frame) override {
    assert(wants(index) && frame.rgba.size() == frame_.rgba.size());
    std::copy(frame.rgba.begin(), frame.rgba.end(), frame_.rgba.begin());
    taken_ = true;
    return {};
  }

  Result<void> finish() override {
    if (!taken_)
      return fail(ErrorCode::bad_value, what_, "frame " + std::to_string(index_) + " was never presented");
    return write_png(file_, frame_);
  }

 private:
  std::filesystem::path file_;
  std::uint64_t index_;
  std::string what_;
  Image frame_;
  bool taken_ = false;
};

}  // namespace

Result<std::unique_ptr<FrameCapture>> open_y4m_capture(const std::filesystem::path& file, int width,
                                                       int height, double fps) {
  const bool integral = fps == std::floor(fps);
  const int num = integral ? static_cast<int>(fps) : static_cast<int>(std::llround(fps * 1000.0));
  auto writer = Y4mWriter::open(file, width, height, num, integral ? 1 : 1000);
  if (!writer) return std::unexpected(writer.error());
  return std::unique_ptr<FrameCapture>(std::make_unique<Y4mCapture>(std::move(*writer)));
}

std::vector<std::uint64_t> strip_indices(std::uint64_t frame_count, int frames) {
  const std::uint64_t n = std::min(static_cast<std::uint64_t>(std::max(1, frames)), frame_count);
  std::vector<std::uint64_t> out;
  for (std::uint64_t k = 0; k < n; ++k) {
    out.push_back(n == 1 ? frame_count / 2
                         : static_cast<std::uint64_t>(
                               std::llround(static_cast<double>(k) * static_cast<double>(frame_count - 1) /
                                            static_cast<double>(n - 1))));
  }
  return out;
}

std::unique_ptr<FrameCapture> strip_capture(const std::filesystem::path& file, int width, int height,
                                            std::uint64_t frame_count, int frames) {
  return std::make_unique<StripCapture>(file, width, height, strip_indices(frame_count, frames));
}

std::unique_ptr<FrameCapture> snapshot_capture(const std::filesystem::path& file, int width, int height,
                                               std::uint64_t index, std::string what) {
  return std::make_unique<SnapshotCapture>(file, width, height, index, std::move(what));
}

bool CaptureSet::wants(std::uint64_t index) const {
  return std::any_of(captures_.begin(), captures_.end(), [&](const auto& c) { return c->wants(index); });
}

Result<void> CaptureSet::take(std::uint64_t index, const Image& frame) {
  for (const auto& c : captures_) {
    if (!c->wants(index)) continue;
    if (auto r = c->take(index, frame); !r) return r;
  }
  return {};
}

Result<void> CaptureSet::finish() {
  Result<void> first;
  for (const auto& c : captures_) {
    if (auto r = c->finish(); !r && first) first = std::move(r);
  }
  return first;
}

}  // namespace signcom::render
