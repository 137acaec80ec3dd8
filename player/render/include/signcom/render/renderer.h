#pragma once
// OpenGL ES 3.0 renderer of an Avatar: GPU skinning (joint matrices in an RGBA32F texture read
// with texelFetch, any joint count up to GL_MAX_TEXTURE_SIZE), morph targets (position and normal
// deltas in an RGBA32F texture; only the active weights are looped over), MSAA into a
// multisampled renderbuffer resolved into the display's framebuffer, a simple lit look (key, fill
// and hemisphere ambient in linear light), sRGB-encoded output.
//
// The GL context must be current on the calling thread for every call. After create(), draw()
// allocates nothing.

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "signcom/core/error.h"
#include "signcom/render/avatar.h"
#include "signcom/render/image.h"
#include "signcom/render/pose.h"

namespace signcom::render {

// Where the virtual camera looks. The default frames the signer like an interpreter facing the
// viewer: centred on the signing space (hips to the top of the head), the camera level with the
// middle of that space, straight in front (+Z), so that the signer addresses the viewer.
struct CameraOptions {
  enum class Framing : std::uint8_t { upper_body, face, node, full_body };
  Framing framing = Framing::upper_body;
  std::string node;                // for Framing::node: the node to centre on (e.g. "RightHand")
  float node_half_height = 0.12f;  // metres shown above and below the node (Framing::node)
  float vertical_fov_deg = 30.0f;
  float yaw_deg = 0.0f;    // turns the camera around the signer's vertical axis
  float pitch_deg = 0.0f;  // positive looks down from above
  float margin = 1.08f;    // framed height multiplier
};

// Where a fixed camera looks: the point it is aimed at and the height it shows above and below that
// point (before CameraOptions::margin). The direction, field of view and margin are the renderer's
// CameraOptions. Framings differ only here, so a camera moves between two of them by
// interpolating these (camera_ease.h).
struct CameraView {
  glm::vec3 centre{0.0f};
  float half_height = 1.0f;
};

struct RenderOptions {
  int samples = 4;  // MSAA samples asked for (clamped to GL_MAX_SAMPLES; 0 or 1: none)
  glm::vec4 clear_color{0.80f, 0.84f, 0.88f, 1.0f};  // sRGB-encoded background
  CameraOptions camera;
};

// GL extension facts and optional entry points, probed once at create().
struct GlCaps {
  int max_samples = 0;
  int max_texture_size = 0;
  int max_vertex_texture_units = 0;
  bool ext_color_buffer_float = false;
  bool khr_debug = false;
};

struct FrameStats {
  std::uint32_t draw_calls = 0;
  std::uint32_t active_morph_targets = 0;  // summed over primitives drawn
  std::uint32_t skinned_joints = 0;
};

class Renderer {
 public:
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  // Uploads the avatar (it must outlive the renderer) and builds the programs for a target of
  // `width` x `height`. ErrorCode::unsupported names what the GL lacks (shader log included).
  static Result<Renderer> create(const Avatar& avatar, int width, int height, const RenderOptions& options);

  // Draws `pose` into framebuffer `target` (the display's), resolving MSAA into it:
  // prepare(pose) then submit(target).
  void draw(const AvatarPose& pose, unsigned target);
  // The CPU part of a frame, no GL call: world and joint matrices, the active morph targets of each
  // primitive, the camera when it follows a node.
  void prepare(const AvatarPose& pose);
  // The GL part: uploads the joint matrices, draws, resolves into `target`.
  void submit(unsigned target);

  // Reads `target` back as RGBA8, rows top first, into `out` (resized once).
  void read_back(unsigned target, Image& out) const;

  // Frames the camera by `camera`'s rule on the rest pose (Framing::node: follows the node from the
  // next prepare() on). The camera is placed at once.
  void set_camera(const CameraOptions& camera);
  // The view `camera`'s framing gives on the rest pose (Framing::node: the node's rest position),
  // with the direction and field of view of the renderer's CameraOptions. Allocates for node only.
  CameraView framed_view(const CameraOptions& camera) const;
  // Places the camera at `view` (direction and field of view unchanged) and re-sorts the blended
  // primitives for it. No allocation: it may be called every frame. A camera that follows a node
  // is re-framed on the node by the next prepare().
  void set_view(const CameraView& view);
  CameraView view() const;
  // The projection times the view matrix of the camera now (for tests and tools).
  const glm::mat4& view_projection() const;
  glm::vec3 camera_position() const;
  // Waits until the GL has carried out every command issued so far (glFinish): a frame's time is
  // then its cost where presenting does not wait for it (the headless display).
  void finish() const;
  const GlCaps& caps() const;
  const FrameStats& last_frame() const;
  int samples() const;  // MSAA samples in use (0: none)

 private:
  struct State;
  explicit Renderer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace signcom::render
