// Plan -> Timeline: idle underneath, per sign playback controllers with held-first-frame transition
// controllers, non-manual layers above, IK for located signs.

#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "signcom/anim/skeleton_mask.h"
#include "signcom/plan/planner.h"

namespace signcom::plan {
namespace {

constexpr PartMask kManualMask = kRightHandMask | kLeftHandMask;
constexpr PartMask kBodyMask =
    part_bit(BodyPart::Spine) | part_bit(BodyPart::Head) | part_bit(BodyPart::Face);
constexpr PartMask kNonManualMask = part_bit(BodyPart::Head) | part_bit(BodyPart::Face);
constexpr int kIdlePriority = -100;
constexpr int kNonManualPriority = 7;
constexpr double kNonManualFade = 0.2;

anim::MotionRef motion_ref(const Occurrence& o, double rate) {
  return {o.sequence, o.frame_in, o.frame_out, rate, o.tier_parts};
}

}  // namespace

Result<anim::Timeline> Planner::build_timeline(const Plan& plan) const {
  anim::Timeline tl(pack_->skeleton(), timeline_options());
  const auto root = anim::Timeline::kRoot;

  anim::ControllerSpec idle;
  idle.label = "idle";
  idle.parts = kAllPartsMask;
  idle.priority = kIdlePriority;
  anim::IdleControl ic;
  ic.params.seed = config_.idle_seed;
  idle.params = ic;
  if (auto r = tl.add_controller(root, std::move(idle)); !r) return std::unexpected(r.error());

  for (std::size_t i = 0; i < plan.signs.size(); ++i) {
    const PlannedSign& p = plan.signs[i];
    const Occurrence& o = *p.occurrence;
    const double rate =
        pack_->sequences()[o.sequence].rate > 0.0 ? pack_->sequences()[o.sequence].rate : 100.0;
    // How long the sign's last frame is held after `end`: the pause and transition into the next
    // sign (it keeps full weight while the next sign's held first frame fades in over it), or the
    // fade back to idle after the last sign.
    const bool last = i + 1 == plan.signs.size();
    const double after = last ? kToRest : plan.signs[i + 1].pause_before + plan.signs[i + 1].transition_in;
    const std::string label = p.gloss + "#" + std::to_string(o.instance);

    anim::PlaybackParams play;
    play.motion = motion_ref(o, rate);
    play.style = p.reverse ? anim::PlayStyle::reverse : anim::PlayStyle::once;
    play.speed = p.speed;
    play.trim_in = p.trim_in;
    play.trim_out = p.trim_out;
    // The held first frame as played.
    const std::uint32_t first_frame = p.reverse ? o.frame_out - 1 - o.trim_out : o.frame_in + o.trim_in;
    anim::PlaybackParams hold;
    hold.motion = {o.sequence, first_frame, first_frame + 1, rate, o.tier_parts};

    for (const auto& [parts, suffix] : {std::pair{kManualMask, "/manual"}, std::pair{kBodyMask, "/body"}}) {
      anim::ControllerSpec in;
      in.label = label + suffix + "/in";
      in.parts = parts;
      in.start = p.start - p.transition_in;
      in.duration = p.transition_in;
      in.fade_in = p.transition_in;
      in.params = hold;
      if (p.transition_in > 0.0)
        if (auto r = tl.add_controller(root, std::move(in)); !r) return std::unexpected(r.error());
      anim::ControllerSpec main;
      main.label = label + suffix;
      main.parts = parts;
      main.start = p.start;
      main.duration = (p.end - p.start) + after;
      main.fade_out = last ? kToRest : 0.0;
      main.params = play;
      if (auto r = tl.add_controller(root, std::move(main)); !r) return std::unexpected(r.error());
    }
    if (p.location) {
      anim::ControllerSpec ik;
      ik.label = label + "/ik";
      ik.parts = part_bit(BodyPart::RightUpper);
      ik.start = p.start - p.transition_in;
      ik.duration = p.end - ik.start + 0.5 * after;
      ik.fade_in = p.transition_in;
      ik.fade_out = 0.5 * after;
      anim::IkParams params;
      params.side = anim::Side::right;
      params.target = *p.location;
      ik.params = params;
      if (auto r = tl.add_controller(root, std::move(ik)); !r) return std::unexpected(r.error());
    }
  }

  for (const NonManual& n : plan.nonmanuals) {
    anim::ControllerSpec c;
    c.label = n.kind == NonManual::Kind::question ? "question" : "negation";
    c.parts = kNonManualMask;
    c.priority = kNonManualPriority;
    c.start = n.start;
    c.duration = n.end - n.start;
    c.fade_in = kNonManualFade;
    c.fade_out = kNonManualFade;
    if (!(c.duration > 0.0)) continue;
    if (n.occurrence) {
      const Occurrence& o = *n.occurrence;
      const double rate =
          pack_->sequences()[o.sequence].rate > 0.0 ? pack_->sequences()[o.sequence].rate : 100.0;
      anim::PlaybackParams play;
      play.motion = motion_ref(o, rate);
      // Stretched over the span: the occurrence's length divided by the span's.
      play.speed = (static_cast<double>(o.frame_count() - 1) / rate) / c.duration;
      if (!(play.speed > 0.0)) continue;
      c.params = play;
    } else {
      // No negation face in the corpus: a head shake of three turns of 8 degrees over the Head joint.
      const int head = pack_->skeleton().find("Head");
      if (head < 0) continue;
      c.parts = part_bit(BodyPart::Head);
      anim::KeyframeParams keys;
      const glm::quat base = rest_rotations_[static_cast<std::size_t>(head)];
      const double step = c.duration / 4.0;
      const float yaw[5] = {0.0f, 8.0f, -8.0f, 8.0f, 0.0f};
      for (int k = 0; k < 5; ++k) {
        const glm::quat q = base * glm::angleAxis(glm::radians(yaw[k]), glm::vec3(0.0f, 1.0f, 0.0f));
        keys.keys.push_back({step * k, {{static_cast<std::uint16_t>(head), q}}});
      }
      c.params = keys;
    }
    if (auto r = tl.add_controller(root, std::move(c)); !r) return std::unexpected(r.error());
  }
  tl.prepare();
  return tl;
}

}  // namespace signcom::plan
