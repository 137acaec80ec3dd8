#pragma once
// Where rendered frames go besides the display: a y4m video of every frame, a contact sheet of
// frames spread over the run, one snapshot. Each output is a FrameCapture; a CaptureSet holds the
// run's outputs behind the same interface. The caller reads a frame back (Renderer::read_back) only
// when wants() says so, and hands it to take() once the frame was presented. No GL here; after
// the factories, take() allocates nothing.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/render/image.h"

namespace signcom::render {

class FrameCapture {
 public:
  virtual ~FrameCapture() = default;
  // Whether frame `index` (counted from 0 over the run) is to be read back for this capture.
  virtual bool wants(std::uint64_t index) const = 0;
  // Frame `index`, read back after it was presented (only frames that wants()): the capture
  // writes or keeps it. Errors: io (a write failed).
  virtual Result<void> take(std::uint64_t index, const Image& frame) = 0;
  // Writes what the capture kept and closes its file. Errors: io, and those of each output.
  virtual Result<void> finish() = 0;
};

// Every frame into a YUV4MPEG2 file (Y4mWriter: even sizes); an integral `fps` is written as
// fps:1, any other as round(1000 fps):1000. Errors: those of Y4mWriter::open.
Result<std::unique_ptr<FrameCapture>> open_y4m_capture(const std::filesystem::path& file, int width,
                                                       int height, double fps);

// The frame indices of a contact sheet of `frames` frames (at least 1, at most `frame_count`)
// spread over a run of `frame_count` frames, first and last included: round(k (F - 1) / (N - 1)),
// the middle frame for N = 1. Ascending.
std::vector<std::uint64_t> strip_indices(std::uint64_t frame_count, int frames);

// A contact sheet (contact_sheet(): one row up to 8 frames, rows of 8 beyond, 2 white pixels
// between) of the frames strip_indices() picks, written as a PNG by finish().
std::unique_ptr<FrameCapture> strip_capture(const std::filesystem::path& file, int width, int height,
                                            std::uint64_t frame_count, int frames);

// Frame `index` as a PNG, written by finish(); finish() fails with ErrorCode::bad_value
// (context `what`) when that frame never came.
std::unique_ptr<FrameCapture> snapshot_capture(const std::filesystem::path& file, int width, int height,
                                               std::uint64_t index, std::string what = "snapshot");

// The run's captures as one: wants() when any wants the frame, take() hands it to those that do,
// finish() finishes each (all of them, whatever fails) and returns the first error.
class CaptureSet final : public FrameCapture {
 public:
  void add(std::unique_ptr<FrameCapture> capture) { captures_.push_back(std::move(capture)); }
  bool empty() const { return captures_.empty(); }
  bool wants(std::uint64_t index) const override;
  Result<void> take(std::uint64_t index, const Image& frame) override;
  Result<void> finish() override;

 private:
  std::vector<std::unique_ptr<FrameCapture>> captures_;
};

}  // namespace signcom::render
