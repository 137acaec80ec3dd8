#include "signcom/app/render_sink.h"
#include "signcom/app/frame_times.h"

#include <GLES3/gl3.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <optional>
#include <ostream>
#include <vector>

#include "signcom/app/pack_search.h"
#include "signcom/face/face_evaluator.h"
#include "signcom/face/face_model.h"
#include "signcom/platform/camera.h"
#include "signcom/platform/clock.h"
#include "signcom/platform/display.h"
#include "signcom/render/avatar.h"
#include "signcom/render/image.h"
#include "signcom/render/pose.h"
#include "signcom/render/describe.h"
#include "signcom/render/renderer.h"
#include "signcom/render/retarget.h"

#ifndef SIGNCOM_INSTALL_PREFIX
#define SIGNCOM_INSTALL_PREFIX "/usr/local"
#endif

namespace signcom::app {
namespace {

using Clock = std::chrono::steady_clock;

// The index of the glTF animation named `spec`, or `spec` read as an index.
Result<int> find_animation(const render::Avatar& avatar, const std::string& spec) {
  if (const int i = avatar.find_animation(spec); i != render::kNone) return i;
  int index = -1;
  const auto r = std::from_chars(spec.data(), spec.data() + spec.size(), index);
  if (r.ec == std::errc() && r.ptr == spec.data() + spec.size() && index >= 0 &&
      static_cast<std::size_t>(index) < avatar.animations.size())
    return index;
  std::string names;
  for (const auto& a : avatar.animations) names += (names.empty() ? "'" : ", '") + a.name + "'";
  return fail(ErrorCode::not_found, "--gltf-animation",
              "found no animation '" + spec + "' in " + avatar.source + ", expected a name or an index < " +
                  std::to_string(avatar.animations.size()) + (names.empty() ? std::string(" (it has none)") : " (" + names + ")"));
}

// --self-view: the user's V4L2 camera, mirrored, in the bottom-right corner of the screen, a quarter
// of its width (8 px margin). One frame is dequeued per rendered frame without waiting; the panel
// keeps the last frame until a new one comes. Owns GL objects: destroyed while the context exists.
constexpr int kSelfViewDivisor = 4;  // the panel is 1/4 of the screen's width
constexpr int kSelfViewMargin = 8;   // pixels from the right and bottom edges

struct SelfView {
  std::unique_ptr<platform::Camera> camera;
  GLuint texture = 0, fbo = 0;
  int width = 0, height = 0;  // of the camera's frames
  std::vector<std::uint8_t> rgba;
  bool have_frame = false;
  std::uint64_t frames = 0, errors = 0;
  SelfView() = default;
  SelfView(const SelfView&) = delete;
  SelfView& operator=(const SelfView&) = delete;
  ~SelfView() {
    if (fbo != 0) glDeleteFramebuffers(1, &fbo);
    if (texture != 0) glDeleteTextures(1, &texture);
  }
};

Result<std::unique_ptr<SelfView>> open_self_view(const std::string& device) {
  platform::CameraConfig cc;
  cc.device = device;
  auto camera = platform::open_v4l2_camera(cc);
  if (!camera) return std::unexpected(camera.error());
  auto v = std::make_unique<SelfView>();
  v->camera = std::move(*camera);
  const platform::CameraFormat f = v->camera->format();
  if (f.width == 0 || f.height == 0 || f.width > 8192 || f.height > 8192)
    return fail(ErrorCode::unsupported, "--self-view", device + ": camera frame size " + std::to_string(f.width) + "x" +
                                                           std::to_string(f.height) + " out of range");
  v->width = static_cast<int>(f.width);
  v->height = static_cast<int>(f.height);
  v->rgba.assign(static_cast<std::size_t>(v->width) * static_cast<std::size_t>(v->height) * 4, 255);
  glActiveTexture(GL_TEXTURE3);
  glGenTextures(1, &v->texture);
  glBindTexture(GL_TEXTURE_2D, v->texture);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, v->width, v->height);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glGenFramebuffers(1, &v->fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, v->fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, v->texture, 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glActiveTexture(GL_TEXTURE0);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    return fail(ErrorCode::unsupported, "--self-view", "the camera texture's framebuffer is incomplete");
  return v;
}

class RenderSinkImpl final : public RenderSink {
 public:
  void present(const FrameOutput& frame) override {
    const auto t0 = Clock::now();
    if (retarget_ && frame.rotations.size() == joint_count_ && frame.translations.size() == joint_count_)
      retarget_->apply(frame.rotations, frame.translations, pose_);
    if (face_) {
      for (std::size_t i = 0; i < marker_map_.size(); ++i) {
        const std::int32_t m = marker_map_[i];
        const bool ok = m >= 0 && static_cast<std::size_t>(m) < frame.markers.size();
        face_markers_[i] = ok ? frame.markers[static_cast<std::size_t>(m)] : glm::vec3(0.0f);
        face_valid_[i] = ok && static_cast<std::size_t>(m) < frame.marker_valid.size()
                             ? frame.marker_valid[static_cast<std::size_t>(m)]
                             : std::uint8_t{0};
      }
      face_->evaluate_blendshapes(face_markers_, face_valid_, face_weights_);
      // The idle layer's blinks close the eyelids over whatever the face model says.
      for (const int b : {blink_left_, blink_right_})
        if (b >= 0) face_weights_[static_cast<std::size_t>(b)] = std::max(face_weights_[static_cast<std::size_t>(b)], frame.blink);
      binding_.apply(face_weights_, pose_);
    }
    draw_and_present(frame.index, t0, frame.marker);
  }

  void present_animation(std::uint64_t index, double time) override {
    const auto t0 = Clock::now();
    if (animation_ >= 0) render::sample_animation(*avatar_, animation_, static_cast<float>(time), pose_);
    draw_and_present(index, t0, false);
  }

  PresentStamp last_present() const override { return last_stamp_; }

  Result<void> finish() override {
    if (y4m_) {
      if (auto c = y4m_->close(); !c && !error_) error_ = c.error();
    }
    if (!strip_path_.empty() && !error_) {
      const int columns = strip_.size() <= 8 ? 0 : 8;
      auto sheet = render::contact_sheet(strip_, columns, 2, 0xffffffffu);
      if (!sheet) return std::unexpected(sheet.error());
      if (auto w = render::write_png(strip_path_, *sheet); !w) return w;
    }
    if (!snapshot_path_.empty() && !error_) {
      if (!snapshot_taken_)
        return fail(ErrorCode::bad_value, "--snapshot-at",
                    "frame " + std::to_string(snapshot_index_) + " was never presented");
      if (auto w = render::write_png(snapshot_path_, snapshot_); !w) return w;
    }
    if (error_) return std::unexpected(*error_);
    return {};
  }

  RenderStats stats() const override {
    RenderStats s;
    s.frames = presented_;
    if (frame_ms_ && cpu_us_ && interval_ms_) {
      s.frame_ms_p50 = frame_ms_->percentile(0.5);
      s.frame_ms_p99 = frame_ms_->percentile(0.99);
      s.frame_ms_max = frame_ms_->max();
      s.cpu_us_p50 = cpu_us_->percentile(0.5);
      s.cpu_us_p99 = cpu_us_->percentile(0.99);
      s.present_interval_ms_p50 = interval_ms_->percentile(0.5);
      s.present_interval_ms_p99 = interval_ms_->percentile(0.99);
    }
    s.gl_renderer = display_->gl_info().renderer;
    return s;
  }

  double animation_duration() const override {
    return animation_ >= 0 ? static_cast<double>(avatar_->animations[static_cast<std::size_t>(animation_)].duration) : 0.0;
  }

  std::uint64_t frame_count() const override { return frame_count_; }

  Result<void> init(const PlayerOptions& o, const pack::PackReader* pack, std::uint64_t frame_count, std::ostream& log);

 private:
  // Latency probe mode: the marker rectangle (top-left origin) cleared to white when `lit`, else to
  // black, over the rendered frame in framebuffer `fb` (bound by Renderer::submit).
  void draw_marker(unsigned fb, bool lit) {
    const int w = display_->width(), h = display_->height();
    const int x0 = std::clamp(marker_rect_[0], 0, w), y0 = std::clamp(marker_rect_[1], 0, h);
    const int x1 = std::clamp(marker_rect_[0] + marker_rect_[2], 0, w);
    const int y1 = std::clamp(marker_rect_[1] + marker_rect_[3], 0, h);
    if (x1 <= x0 || y1 <= y0) return;
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glEnable(GL_SCISSOR_TEST);
    glScissor(x0, h - y1, x1 - x0, y1 - y0);  // GL's origin is the bottom left
    const float v = lit ? 1.0f : 0.0f;
    glClearColor(v, v, v, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
  }

  // --self-view: uploads the camera's next frame (if one is ready) and blits the last one, mirrored
  // left-right and upright, into the bottom-right corner of framebuffer `fb`.
  void draw_self_view(unsigned fb) {
    SelfView& v = *self_view_;
    auto f = v.camera->capture(0);
    if (!f) {
      ++v.errors;
    } else if (*f && !(*f)->corrupt && static_cast<int>((*f)->width) == v.width &&
               static_cast<int>((*f)->height) == v.height && (*f)->luma.size() * 4 == v.rgba.size()) {
      const auto luma = (*f)->luma;
      for (std::size_t i = 0; i < luma.size(); ++i) {
        std::uint8_t* p = v.rgba.data() + 4 * i;
        p[0] = p[1] = p[2] = luma[i];
      }
      glActiveTexture(GL_TEXTURE3);
      glBindTexture(GL_TEXTURE_2D, v.texture);
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, v.width, v.height, GL_RGBA, GL_UNSIGNED_BYTE, v.rgba.data());
      glActiveTexture(GL_TEXTURE0);
      v.have_frame = true;
      ++v.frames;
    }
    if (!v.have_frame) return;
    const int w = display_->width(), h = display_->height();
    const int pw = w / kSelfViewDivisor, ph = pw * v.height / v.width;
    const int x0 = w - pw - kSelfViewMargin, y0 = kSelfViewMargin;  // GL: y from the bottom
    if (pw <= 0 || ph <= 0 || x0 < 0 || y0 + ph > h) return;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, v.fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fb);
    // The texture's row 0 is the image's top: reversing both source axes gives upright and mirrored.
    glBlitFramebuffer(v.width, v.height, 0, 0, x0, y0, x0 + pw, y0 + ph, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
  }

  void draw_and_present(std::uint64_t index, Clock::time_point t0, bool marker) {
    renderer_->prepare(pose_);
    const auto t1 = Clock::now();
    const unsigned fb = display_->framebuffer();
    renderer_->submit(fb);
    if (self_view_) draw_self_view(fb);
    if (marker_enabled_) draw_marker(fb, marker);
    const bool to_strip = strip_next_ < strip_index_.size() && strip_index_[strip_next_] == index;
    const bool to_snapshot = !snapshot_path_.empty() && index == snapshot_index_;
    if (y4m_ || to_strip || to_snapshot) {
      renderer_->read_back(fb, frame_);
      if (to_strip) std::copy(frame_.rgba.begin(), frame_.rgba.end(), strip_[strip_next_++].rgba.begin());
      if (to_snapshot) {
        std::copy(frame_.rgba.begin(), frame_.rgba.end(), snapshot_.rgba.begin());
        snapshot_taken_ = true;
      }
    } else if (display_->kind() == platform::DisplayKind::headless) {
      glFinish();  // Headless present() only flushes: wait for the frame so that frame_ms is its cost.
    }
    auto timing = display_->present();
    const auto t2 = Clock::now();
    if (!timing) {
      if (!error_) error_ = timing.error();
      last_stamp_ = PresentStamp{};
    } else {
      // Headless: no scan-out, its FrameTiming is a frame clock; the frame is complete when
      // present() returns (read back or glFinish before it), stamped here on CLOCK_MONOTONIC.
      switch (display_->kind()) {
        case platform::DisplayKind::headless: last_stamp_ = PresentStamp{platform::monotonic_ns(), false, 0}; break;
        case platform::DisplayKind::kms: last_stamp_ = PresentStamp{timing->present_ns, true, 1}; break;
        default: last_stamp_ = PresentStamp{timing->present_ns, false, 0}; break;
      }
      if (presented_ > 0)
        interval_ms_->add(static_cast<float>(static_cast<double>(timing->present_ns - last_present_ns_) * 1e-6));
      last_present_ns_ = timing->present_ns;
    }
    ++presented_;
    frame_ms_->add(std::chrono::duration<float, std::milli>(t2 - t0).count());
    cpu_us_->add(std::chrono::duration<float, std::micro>(t1 - t0).count());
    // The y4m output is written after present (and its stamp): it is this frame leaving the display,
    // which a reader of --out (a FIFO) may time as the frame's appearance.
    if (y4m_ && !error_) {
      if (auto w = y4m_->write(frame_); !w) error_ = w.error();
    }
  }

  // Declared first: destroyed last, after the GL objects below (the context must still exist).
  std::unique_ptr<platform::Display> display_;
  std::unique_ptr<SelfView> self_view_;  // --self-view (GL objects: destroyed before the display)
  std::unique_ptr<render::Avatar> avatar_;
  std::optional<render::Renderer> renderer_;
  std::optional<render::Retargeter> retarget_;
  std::size_t joint_count_ = 0;
  std::optional<face::FaceEvaluator> face_;
  render::FaceBinding binding_;
  std::vector<std::int32_t> marker_map_;
  std::vector<glm::vec3> face_markers_;
  std::vector<std::uint8_t> face_valid_;
  std::vector<float> face_weights_;
  int blink_left_ = -1, blink_right_ = -1;
  int animation_ = -1;
  render::AvatarPose pose_;
  render::Image frame_;
  std::optional<render::Y4mWriter> y4m_;
  std::filesystem::path strip_path_, snapshot_path_;
  std::vector<std::uint64_t> strip_index_;
  std::vector<render::Image> strip_;
  std::size_t strip_next_ = 0;
  std::uint64_t snapshot_index_ = 0;
  render::Image snapshot_;
  bool snapshot_taken_ = false;
  // Per-frame timings, the last FrameTimes::kWindow frames (frame_times.h); set by init().
  std::optional<FrameTimes> frame_ms_, cpu_us_, interval_ms_;
  std::int64_t last_present_ns_ = 0;
  std::uint64_t presented_ = 0;
  std::uint64_t frame_count_ = 0;
  std::optional<Error> error_;
  bool marker_enabled_ = false;  // --probe-log: the marker patch is drawn (lit or dark) every frame
  std::array<int, 4> marker_rect_{};
  PresentStamp last_stamp_;
};

Result<void> RenderSinkImpl::init(const PlayerOptions& o, const pack::PackReader* pack, std::uint64_t frame_count,
                                  std::ostream& log) {
  auto kind = platform::parse_display_kind(o.display);
  if (!kind) return std::unexpected(kind.error());
  if (!o.out_y4m.empty() && (o.width % 2 != 0 || o.height % 2 != 0))
    return fail(ErrorCode::bad_value, "--size",
                std::to_string(o.width) + "x" + std::to_string(o.height) + " is odd, expected even sizes for --out (4:2:0 y4m)");

  const std::filesystem::path avatar_path = o.avatar.empty() ? default_avatar_path() : std::filesystem::path(o.avatar);
  auto avatar = render::load_avatar(avatar_path);
  if (!avatar) return std::unexpected(avatar.error());
  avatar_ = std::make_unique<render::Avatar>(std::move(*avatar));

  if (o.gltf_animation) {
    auto a = find_animation(*avatar_, *o.gltf_animation);
    if (!a) return std::unexpected(a.error());
    animation_ = *a;
    if (frame_count == 0) {
      const double d = o.duration ? *o.duration : std::max(0.0, animation_duration());
      frame_count = static_cast<std::uint64_t>(std::floor(d * o.fps)) + 1;
    }
  } else if (pack != nullptr) {
    const Skeleton& sk = pack->skeleton();
    joint_count_ = sk.joint_count();
    auto map = render::RigMap::guess(sk, *avatar_);
    if (!map) return std::unexpected(map.error());
    auto rt = render::Retargeter::create(sk, *avatar_, *map);
    if (!rt) return std::unexpected(rt.error());
    retarget_.emplace(std::move(*rt));
    if (!retarget_->report().corpus_unmapped.empty()) {
      log << "signcom-player: " << avatar_path.string() << " lacks " << retarget_->report().corpus_unmapped.size()
          << " corpus joints (they are not shown):";
      for (const auto& n : retarget_->report().corpus_unmapped) log << ' ' << n;
      log << '\n';
    }
    const auto section = pack->face_section();
    if (!o.face) {
      log << "signcom-player: the face is off (--no-face): it keeps its rest shape\n";
    } else if (section.empty()) {
      log << "signcom-player: warning: the pack has no face section: the face keeps its rest shape\n";
    } else {
      auto model = face::parse_face_section(section);
      if (!model) return std::unexpected(model.error());
      std::vector<std::string> names = model->blendshape_names;
      auto ev = face::FaceEvaluator::create(std::move(*model), names);
      if (!ev) return std::unexpected(ev.error());
      face_.emplace(std::move(*ev));
      std::span<const std::string> labels;
      for (const auto& seq : pack->sequences())
        if (!seq.marker_labels.empty()) {
          labels = seq.marker_labels;
          break;
        }
      marker_map_ = !labels.empty() ? face_->marker_map(labels) : std::vector<std::int32_t>(face_->marker_count(), -1);
      face_markers_.assign(marker_map_.size(), glm::vec3(0.0f));
      face_valid_.assign(marker_map_.size(), 0);
      face_weights_.assign(names.size(), 0.0f);
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i] == "eyeBlinkLeft") blink_left_ = static_cast<int>(i);
        if (names[i] == "eyeBlinkRight") blink_right_ = static_cast<int>(i);
      }
      binding_ = render::FaceBinding::create(*avatar_, names);
      if (binding_.scheme() == render::FaceBinding::Scheme::none) {
        log << "signcom-player: " << avatar_path.string()
            << " has no face target the player knows (ARKit, Rocketbox or VRM expressions): the face keeps its "
               "rest shape (--describe-avatar)\n";
      } else if (!binding_.missing().empty()) {
        log << "signcom-player: " << avatar_path.string() << "'s face (" << render::scheme_name(binding_.scheme())
            << ") shows " << names.size() - binding_.missing().size() << " of the face model's " << names.size()
            << " blendshapes; not shown:";
        for (const auto& n : binding_.missing()) log << ' ' << n;
        log << '\n';
      }
    }
  }

  platform::DisplayOptions dopt;
  dopt.width = o.width;
  dopt.height = o.height;
  dopt.frame_rate = o.fps;
  auto display = platform::open_display(*kind, dopt);
  if (!display) return std::unexpected(display.error());
  display_ = std::move(*display);
  const int w = display_->width(), h = display_->height();

  render::RenderOptions ropt;
  using F = render::CameraOptions::Framing;
  ropt.camera.framing = o.camera == "face" ? F::face : o.camera == "full_body" ? F::full_body : F::upper_body;
  auto renderer = render::Renderer::create(*avatar_, w, h, ropt);
  if (!renderer) return std::unexpected(renderer.error());
  renderer_.emplace(std::move(*renderer));
  pose_ = render::AvatarPose::rest(*avatar_);

  frame_.width = w;
  frame_.height = h;
  frame_.rgba.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4, 0);
  if (!o.out_y4m.empty()) {
    const bool integral = o.fps == std::floor(o.fps);
    auto y = render::Y4mWriter::open(o.out_y4m, w, h, integral ? static_cast<int>(o.fps) : static_cast<int>(std::llround(o.fps * 1000.0)),
                                     integral ? 1 : 1000);
    if (!y) return std::unexpected(y.error());
    y4m_.emplace(std::move(*y));
  }
  if (!o.strip.empty()) {
    strip_path_ = o.strip;
    const std::uint64_t n = std::min<std::uint64_t>(static_cast<std::uint64_t>(std::max(1, o.strip_frames)), frame_count);
    for (std::uint64_t k = 0; k < n; ++k)
      strip_index_.push_back(n == 1 ? frame_count / 2
                                    : static_cast<std::uint64_t>(std::llround(static_cast<double>(k) *
                                                                              static_cast<double>(frame_count - 1) /
                                                                              static_cast<double>(n - 1))));
    strip_.assign(n, frame_);
  }
  if (o.snapshot_at) {
    snapshot_path_ = o.snapshot;
    snapshot_index_ = std::min<std::uint64_t>(static_cast<std::uint64_t>(std::llround(*o.snapshot_at * o.fps)),
                                              frame_count > 0 ? frame_count - 1 : 0);
    snapshot_ = frame_;
  }
  if (!o.self_view.empty()) {
    auto v = open_self_view(o.self_view);
    if (!v) return std::unexpected(v.error());
    self_view_ = std::move(*v);
    log << "signcom-player: self-view " << o.self_view << ": " << self_view_->width << "x" << self_view_->height
        << ", mirrored in the bottom-right corner\n";
  }
  marker_enabled_ = !o.probe_log.empty();
  marker_rect_ = o.marker_rect;
  frame_count_ = frame_count;
  frame_ms_.emplace(frame_count);
  cpu_us_.emplace(frame_count);
  interval_ms_.emplace(frame_count);
  return {};
}

}  // namespace

Result<std::unique_ptr<RenderSink>> RenderSink::open(const PlayerOptions& options, const pack::PackReader* pack,
                                                     std::uint64_t frame_count, std::ostream& log) {
  auto sink = std::make_unique<RenderSinkImpl>();
  if (auto r = sink->init(options, pack, frame_count, log); !r) return std::unexpected(r.error());
  return std::unique_ptr<RenderSink>(std::move(sink));
}

int side_by_side_cli(std::span<const std::string_view> args, std::ostream& out, std::ostream& err) {
  if (args.size() != 3) {
    err << "usage: signcom-player side-by-side LEFT.y4m RIGHT.y4m OUT.y4m\n";
    return 1;
  }
  auto frames = render::y4m_side_by_side(args[0], args[1], args[2]);
  if (!frames) {
    err << "signcom-player: " << frames.error().to_string() << '\n';
    return 1;
  }
  out << "wrote " << args[2] << ": " << *frames << " frames, " << args[0] << " | " << args[1] << '\n';
  return 0;
}

int describe_avatar(const PlayerOptions& o, std::ostream& out, std::ostream& err) {
  const std::filesystem::path path = o.avatar.empty() ? default_avatar_path() : std::filesystem::path(o.avatar);
  auto avatar = render::load_avatar(path);
  if (!avatar) {
    err << "signcom-player: " << avatar.error().to_string() << '\n';
    return 1;
  }
  std::optional<pack::PackReader> pack;
  std::vector<std::string> face_names;
  if (!o.pack.empty()) {
    if (auto p = pack::PackReader::open(o.pack)) {
      pack.emplace(std::move(*p));
      if (auto model = face::parse_face_section(pack->face_section())) face_names = model->blendshape_names;
    } else {
      err << "signcom-player: " << p.error().to_string() << " (the corpus and face mapping are not shown)\n";
    }
  }
  out << render::describe_avatar(*avatar, pack ? &pack->skeleton() : nullptr, face_names);
  return 0;
}

std::filesystem::path default_avatar_path() {
  const std::filesystem::path rel = "assets/avatars/VALID_White_F_1_Casual.glb";
  const std::filesystem::path installed_rel = "share/signcom/avatars/VALID_White_F_1_Casual.glb";
  std::error_code ec;
  if (std::filesystem::exists(rel, ec)) return rel;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto p = exe.parent_path().parent_path() / installed_rel;
    if (std::filesystem::exists(p, ec)) return p;
    // A build inside a checkout, run from elsewhere: the checkout's avatar.
    if (const auto c = find_checkout(exe.parent_path()); !c.empty() && std::filesystem::exists(c / rel, ec))
      return c / rel;
  }
  const auto installed = std::filesystem::path(SIGNCOM_INSTALL_PREFIX) / installed_rel;
  if (std::filesystem::exists(installed, ec)) return installed;
  return rel;
}

}  // namespace signcom::app
