// Building a Timeline: validation of the specs and the buffers evaluate() needs.

#include "signcom/anim/timeline.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "timeline_internal.h"

namespace signcom::anim {
namespace {

bool finite_nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}

std::string where_of(const std::string& label, std::size_t index) {
  return label.empty() ? "controller " + std::to_string(index) : label;
}

}  // namespace

float fade_weight(double t, double start, double end, double fade_in, double fade_out, FadeCurve curve) {
  if (!(t >= start) || !(t <= end)) return 0.0f;
  const double length = end - start;
  if (std::isfinite(length) && fade_in + fade_out > length && fade_in + fade_out > 0.0) {
    const double s = length / (fade_in + fade_out);
    fade_in *= s;
    fade_out *= s;
  }
  double w = 1.0;
  if (fade_in > 0.0) w = std::min(w, (t - start) / fade_in);
  if (fade_out > 0.0 && std::isfinite(end)) w = std::min(w, (end - t) / fade_out);
  w = std::clamp(w, 0.0, 1.0);
  if (curve == FadeCurve::smooth) w = w * w * (3.0 - 2.0 * w);
  return static_cast<float>(w);
}

Timeline::Timeline(Skeleton skeleton, TimelineOptions options)
    : skeleton_(std::move(skeleton)), masks_(skeleton_), options_(std::move(options)) {
  const std::size_t n = skeleton_.joint_count();
  if (options_.rest_rotations.size() != n) options_.rest_rotations.assign(n, glm::quat(1, 0, 0, 0));
  if (options_.rest_translations.size() != n) options_.rest_translations = skeleton_.offsets;
  rest_groups_.assign(blend_group_count(n), BlendGroup{});
  write_groups(options_.rest_rotations, options_.rest_translations, rest_groups_);
  if (!options_.neutral_markers.empty() && options_.neutral_markers.size() != options_.marker_count)
    options_.neutral_markers.clear();
  Node root;
  root.spec.label = "root";
  nodes_.push_back(std::move(root));
  for (std::uint16_t j : masks_.joints(BodyPart::Spine)) spine_joints_.push_back(j);
  if (n > 0) hips_ = 0;
  head_ = skeleton_.find("Head");
  if (!options_.gaze_enabled) options_.gaze_source = GazeSource::off;
  options_.gaze_enabled = options_.gaze_source != GazeSource::off;
  if (options_.gaze_viewer) viewer_point_ = *options_.gaze_viewer;
  idle_level_ = options_.idle_motion ? 1.0 : 0.0;
  idle_amount_ = static_cast<float>(idle_level_);
}

Timeline::Timeline(Timeline&&) noexcept = default;
Timeline& Timeline::operator=(Timeline&&) noexcept = default;
Timeline::~Timeline() = default;

Result<BlenderId> Timeline::add_blender(BlenderId parent, BlenderSpec spec) {
  if (parent >= nodes_.size())
    return fail(ErrorCode::not_found, spec.label,
                "parent blender " + std::to_string(parent) + " does not exist");
  if (!(spec.weight >= 0.0f && spec.weight <= 1.0f))
    return fail(ErrorCode::bad_value, spec.label, "blender weight must be in [0, 1]");
  const auto id = static_cast<BlenderId>(nodes_.size());
  const auto order = static_cast<std::uint32_t>(nodes_.size() + controllers_.size());
  nodes_[parent].children.push_back({true, id, spec.priority, 0.0, order, 0.0});
  Node node;
  node.spec = std::move(spec);
  node.parent = parent;
  node.order = order;
  nodes_.push_back(std::move(node));
  prepared_ = false;
  return id;
}

Result<ControllerId> Timeline::add_controller(BlenderId parent, ControllerSpec spec) {
  const std::string where = where_of(spec.label, controllers_.size());
  const std::size_t n = skeleton_.joint_count();
  if (parent >= nodes_.size())
    return fail(ErrorCode::not_found, where, "parent blender " + std::to_string(parent) + " does not exist");
  if (spec.parts == 0 || (spec.parts & ~kAllPartsMask) != 0)
    return fail(ErrorCode::bad_value, where, "parts must name at least one body part");
  if (!std::isfinite(spec.start) || !finite_nonneg(spec.fade_in) || !finite_nonneg(spec.fade_out) ||
      !(spec.duration >= 0.0))
    return fail(ErrorCode::bad_value, where,
                "start, duration and fades must be finite, fades and duration >= 0");
  if (!(spec.weight >= 0.0f && spec.weight <= 1.0f))
    return fail(ErrorCode::bad_value, where, "weight must be in [0, 1]");
  Ctrl c;
  c.joint_weights.assign(n, 0.0f);
  masks_.fill_weights(spec.parts, 1.0f, c.joint_weights);
  for (const auto& [joint, w] : spec.joint_weights) {
    if (joint >= n)
      return fail(ErrorCode::bad_value, where, "joint " + std::to_string(joint) + " is outside the skeleton");
    if (!(w >= 0.0f && w <= 1.0f)) return fail(ErrorCode::bad_value, where, "joint weight must be in [0, 1]");
    if (masks_.contains(spec.parts, joint)) c.joint_weights[joint] = w;
  }

  double natural = kForever;
  if (const auto* p = std::get_if<PlaybackParams>(&spec.params)) {
    if (!playback_valid(*p))
      return fail(
          ErrorCode::bad_value, where,
          "playback needs frame_out > frame_in, rate and speed > 0, trims >= 0 leaving a frame, repeat >= 1");
    natural = play_length(*p);
  } else if (const auto* k = std::get_if<KeyframeParams>(&spec.params)) {
    if (k->keys.empty()) return fail(ErrorCode::bad_value, where, "keyframes need at least one key");
    for (std::size_t i = 0; i < k->keys.size(); ++i) {
      if (!finite_nonneg(k->keys[i].time) || (i > 0 && !(k->keys[i].time > k->keys[i - 1].time)))
        return fail(ErrorCode::bad_value, where, "key times must be >= 0 and strictly increasing");
      for (const JointRotation& jr : k->keys[i].joints) {
        if (jr.joint >= n) return fail(ErrorCode::bad_value, where, "key joint is outside the skeleton");
        if (masks_.contains(spec.parts, jr.joint) &&
            std::find(c.key_joints.begin(), c.key_joints.end(), jr.joint) == c.key_joints.end())
          c.key_joints.push_back(jr.joint);
      }
    }
    std::sort(c.key_joints.begin(), c.key_joints.end());
    // Joints in the mask but in no key take no weight.
    for (std::size_t j = 0; j < n; ++j)
      if (!std::binary_search(c.key_joints.begin(), c.key_joints.end(), static_cast<std::uint16_t>(j)))
        c.joint_weights[j] = 0.0f;
    const std::size_t kj = c.key_joints.size();
    c.key_times.resize(k->keys.size());
    c.key_rot.assign(k->keys.size() * kj, glm::quat(1, 0, 0, 0));
    std::vector<std::uint8_t> set(k->keys.size() * kj, 0);
    for (std::size_t i = 0; i < k->keys.size(); ++i) {
      c.key_times[i] = k->keys[i].time;
      for (const JointRotation& jr : k->keys[i].joints) {
        const auto it = std::lower_bound(c.key_joints.begin(), c.key_joints.end(), jr.joint);
        if (it == c.key_joints.end() || *it != jr.joint) continue;
        const auto col = static_cast<std::size_t>(it - c.key_joints.begin());
        c.key_rot[i * kj + col] = glm::normalize(jr.rotation);
        set[i * kj + col] = 1;
      }
    }
    // Fill gaps from the nearest earlier key, else the nearest later one.
    for (std::size_t col = 0; col < kj; ++col) {
      std::ptrdiff_t first_set = -1;
      for (std::size_t i = 0; i < k->keys.size(); ++i)
        if (set[i * kj + col]) {
          first_set = static_cast<std::ptrdiff_t>(i);
          break;
        }
      assert(first_set >= 0);
      for (std::size_t i = 0; i < k->keys.size(); ++i) {
        if (set[i * kj + col]) continue;
        c.key_rot[i * kj + col] = static_cast<std::ptrdiff_t>(i) < first_set
                                      ? c.key_rot[static_cast<std::size_t>(first_set) * kj + col]
                                      : c.key_rot[(i - 1) * kj + col];
      }
    }
    natural = c.key_times.back();
  } else if (const auto* ik = std::get_if<IkParams>(&spec.params)) {
    const std::string side = ik->side == Side::right ? "Right" : "Left";
    c.shoulder = skeleton_.find(side + "Arm");
    c.elbow = skeleton_.find(side + "ForeArm");
    c.wrist = skeleton_.find(side + "Hand");
    if (c.shoulder <= 0 || c.elbow < 0 || c.wrist < 0 ||
        skeleton_.parents[static_cast<std::size_t>(c.elbow)] != c.shoulder ||
        skeleton_.parents[static_cast<std::size_t>(c.wrist)] != c.elbow)
      return fail(ErrorCode::not_found, where,
                  "IK needs joints " + side + "Arm > " + side + "ForeArm > " + side + "Hand chained");
    if (!std::isfinite(ik->target.x + ik->target.y + ik->target.z) ||
        (ik->pole && !std::isfinite(ik->pole->x + ik->pole->y + ik->pole->z)))
      return fail(ErrorCode::bad_value, where, "IK target and pole must be finite");
  } else if (const auto* idle = std::get_if<IdleControl>(&spec.params)) {
    if (idle->base) {
      PlaybackParams probe;
      probe.motion = *idle->base;
      if (!playback_valid(probe))
        return fail(ErrorCode::bad_value, where, "idle base needs a valid motion range");
    }
  }

  c.start = spec.start;
  c.end = spec.start + (spec.duration > 0.0 ? spec.duration : natural);
  c.priority = spec.priority ? *spec.priority : default_priority(spec.parts);
  c.parent = parent;
  c.order = static_cast<std::uint32_t>(nodes_.size() + controllers_.size());
  c.spec = std::move(spec);
  const auto id = static_cast<ControllerId>(controllers_.size());
  if (!std::holds_alternative<IkParams>(c.spec.params))
    nodes_[parent].children.push_back({false, id, c.priority, c.start, c.order, c.end});
  controllers_.push_back(std::move(c));
  prepared_ = false;
  return id;
}

std::size_t Timeline::controller_count() const {
  return controllers_.size();
}
std::size_t Timeline::blender_count() const {
  return nodes_.size();
}

ControllerInfo Timeline::controller(ControllerId i) const {
  assert(i < controllers_.size());
  const Ctrl& c = controllers_[i];
  return {&c.spec, c.parent, c.start, c.end};
}

const BlenderSpec& Timeline::blender(BlenderId b) const {
  assert(b < nodes_.size());
  return nodes_[b].spec;
}

double Timeline::end_time() const {
  double end = 0.0;
  for (const Ctrl& c : controllers_)
    if (std::isfinite(c.end)) end = std::max(end, c.end);
  return end;
}

void Timeline::prepare() {
  const std::size_t n = skeleton_.joint_count();
  const std::size_t m = options_.marker_count;
  for (Node& node : nodes_) {
    std::stable_sort(node.children.begin(), node.children.end(),
                     [](const TimelineChild& a, const TimelineChild& b) {
                       if (a.priority != b.priority) return a.priority > b.priority;
                       if (a.start != b.start) return a.start > b.start;
                       return a.order > b.order;
                     });
    node.live.clear();
    node.live.reserve(node.children.size());
    node.live_from = 1.0;  // empty range: the first evaluation fills the list
    node.live_to = 0.0;
    node.blend.assign(blend_group_count(n), BlendGroup{});
    node.mpos.assign(m, glm::vec3(0.0f));
    node.macc.assign(m, 0.0f);
    node.mrem.assign(m, 1.0f);
  }
  ik_order_.clear();
  playback_windows_.clear();
  for (std::size_t i = 0; i < controllers_.size(); ++i) {
    Ctrl& c = controllers_[i];
    if (std::holds_alternative<PlaybackParams>(c.spec.params))
      playback_windows_.push_back({c.start, c.end, static_cast<std::uint32_t>(i)});
    if (std::holds_alternative<IkParams>(c.spec.params)) {
      ik_order_.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    if (c.rot.size() != n) {
      c.rot = options_.rest_rotations;
      c.trans = options_.rest_translations;
    }
    if (c.mpos.size() != m) {
      c.mpos.assign(m, glm::vec3(0.0f));
      c.mvalid.assign(m, 0);
    }
    if (std::holds_alternative<IdleControl>(c.spec.params) && c.base_rot.size() != n) {
      c.base_rot = options_.rest_rotations;
      c.base_trans = options_.rest_translations;
    }
  }
  // By start, so that evaluate() finds the windows around a time by binary search.
  std::stable_sort(playback_windows_.begin(), playback_windows_.end(),
                   [](const PlaybackWindow& a, const PlaybackWindow& b) { return a.start < b.start; });
  longest_window_ = 0.0;
  for (const PlaybackWindow& w : playback_windows_)
    if (w.end > w.start) longest_window_ = std::max(longest_window_, w.end - w.start);
  std::stable_sort(ik_order_.begin(), ik_order_.end(), [this](std::uint32_t a, std::uint32_t b) {
    return controllers_[a].start < controllers_[b].start;
  });
  ones_.assign(n, 1.0f);
  marker_weights_.assign(m, 0.0f);
  marker_valid_.assign(m, 1);
  model_rot_.assign(n, glm::quat(1, 0, 0, 0));
  model_pos_.assign(n, glm::vec3(0.0f));
  prepare_gaze();
  prepared_ = true;
}

}  // namespace signcom::anim
