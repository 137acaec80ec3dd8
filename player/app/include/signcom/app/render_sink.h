#pragma once
// The rendering FrameSink of signcom-player (--display headless|x11|kms): thin wiring over the
// render library. Per frame: the corpus pose retargeted onto the avatar (render::Retargeter,
// RigMap::guess), FrameOutput::face_weights (the face job's, face/face_job.h) bound to morph
// targets by name (render::FaceBinding), the camera's eased move (render::CameraEase), the
// Renderer's prepare and submit into the display's framebuffer, the overlay passes
// (render/overlay.h), a read-back only when a capture wants the frame, Display::present, then the
// capture (render/capture.h). The present timestamps and frame times are recorded
// (FrameSink::last_present, from FrameTiming alone: the frame frames_behind names; the page flip
// or the swap's return as its source says; for a frame clock (headless), CLOCK_MONOTONIC once the
// frame is complete after present()). Latency probe (--probe-log,
// docs/latency.md): the --marker-rect patch is lit in frames with FrameOutput::marker and dark in
// the others. --self-view DEVICE: a V4L2 camera's frames, mirrored, in the bottom-right corner (a
// quarter of the width). Outputs: every frame into a y4m file (written after present, so a FIFO
// reader sees each frame once it was presented), a contact sheet of frames evenly spread over the
// run, one snapshot PNG. No graphics-API type in this header and no graphics-API call in
// signcom::app: built without the renderer, open() fails with ErrorCode::unsupported
// (src/render_sink_none.cpp).

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>

#include "signcom/app/frame_loop.h"
#include "signcom/app/frame_sink.h"
#include "signcom/app/options.h"
#include "signcom/core/error.h"
#include "signcom/pack/pack_reader.h"

namespace signcom::app {

// Timing of the rendered frames (percentiles over every presented frame).
struct RenderStats {
  std::uint64_t frames = 0;
  double frame_ms_p50 = 0.0;  // wall time of present(): retarget, face binding, draw, read-back, swap / flip
  double frame_ms_p99 = 0.0;
  double frame_ms_max = 0.0;
  double cpu_us_p50 = 0.0;  // the part before the driver: retarget + face binding + Renderer::prepare
  double cpu_us_p99 = 0.0;
  double present_interval_ms_p50 = 0.0;  // between successive FrameTiming::present_ns
  double present_interval_ms_p99 = 0.0;
  std::string gl_renderer;  // GL_RENDERER of the display's context
};

// Where the camera looks (render::CameraView): the point it is aimed at, in the avatar's metres,
// and the height it shows above and below that point.
struct CameraAim {
  glm::vec3 centre{0.0f};
  float half_height = 0.0f;
};

class RenderSink : public FrameSink {
 public:
  // Opens the display named by options.display (not "none"), loads the avatar (options.avatar or
  // default_avatar_path()), binds it to `pack`'s skeleton (`pack` may be null: with
  // --gltf-animation, or to show the rest pose) and its morph targets to `face_names` (the names of
  // FrameOutput::face_weights, face::FaceJob::blendshape_names(); empty: no face model, the face
  // keeps its rest shape) and opens the outputs. `frame_count` is the number of frames the run will
  // present (the strip's and the snapshot's frame indices and the timing buffers depend on it); 0
  // with --gltf-animation: --duration, else the animation's length, at --fps.
  // Errors: display (unsupported / io), avatar (io, syntax, unsupported: named by the loader), no
  // rig map (not_found), unknown --camera (not_found), odd size with --out (bad_value), outputs not
  // writable (io). Warnings (what the avatar lacks) go to `log`.
  static Result<std::unique_ptr<RenderSink>> open(const PlayerOptions& options, const pack::PackReader* pack,
                                                  std::span<const std::string> face_names,
                                                  std::uint64_t frame_count, std::ostream& log);

  // Moves the camera to the framing of `preset` (upper_body, face or full_body, those of --camera)
  // from wherever it is, over render::kCameraEaseSeconds (0.4 s) with a smoothstep, timed by the
  // presented frames' FrameOutput::time (or present_animation's time): the frame presented next is
  // one frame period into the move. Errors: not_found naming an unknown preset (the camera stays).
  Result<void> set_camera(std::string_view preset) override = 0;
  // Where the camera of the frame presented last looked (during a move: that frame's point of it).
  virtual CameraAim camera_aim() const = 0;
  // Draws frame `index` of the avatar's own animation (options.gltf_animation) at `time` seconds.
  virtual void present_animation(std::uint64_t index, double time) = 0;
  // Closes the y4m file and writes the strip and the snapshot; the first error met while
  // presenting (a write or a present that failed) is returned here.
  virtual Result<void> finish() = 0;
  virtual RenderStats stats() const = 0;
  // The duration of options.gltf_animation in seconds (0 when not playing one).
  virtual double animation_duration() const = 0;
  // The frames the run presents (frame_count given to open(), or computed for an animation).
  virtual std::uint64_t frame_count() const = 0;
};

// Copies the render timings into the loop's statistics (stats_to_json writes them).
void add_render_stats(LoopStats& stats, const RenderStats& render);

// One line for the console: frames, GL renderer, frame_ms p50 / p99, CPU time outside GL.
std::string render_summary(const RenderStats& render);

// The default avatar, VALID_White_F_1_Casual.glb (docs/avatar.md says why): assets/avatars/ under
// the working directory if it exists, else <executable dir>/../share/signcom/avatars/, else
// assets/avatars/ of the checkout above the executable (find_checkout), else the same under the
// configured install prefix (CMAKE_INSTALL_PREFIX); the working-directory path when none exists
// (so the error names it). The generated signer (assets/avatar/signer.glb) stays installed as a
// fallback: --avatar or the configuration's avatar key choose it.
std::filesystem::path default_avatar_path();

// --describe-avatar: loads options.avatar (or the default) and prints render::describe_avatar()
// to `out`, with the corpus and face mapping of options.pack when it opens. Returns the exit
// status (1 after printing the error to `err` when the avatar does not load).
int describe_avatar(const PlayerOptions& options, std::ostream& out, std::ostream& err);

// `signcom-player side-by-side LEFT.y4m RIGHT.y4m OUT.y4m`: the two videos joined left and right
// (render::y4m_side_by_side; `make demo` shows two avatars signing the same story this way).
// Returns the exit status.
int side_by_side_cli(std::span<const std::string_view> args, std::ostream& out, std::ostream& err);

// --gltf-animation: plays the avatar's own animation (no pack) on the chosen display for
// --duration seconds (default: the animation's duration) at --fps; writes the outputs and the
// stats. Returns the exit status (0, or 1 after printing the error to `err`).
int run_gltf_animation(const PlayerOptions& options, std::ostream& out, std::ostream& err);

}  // namespace signcom::app
