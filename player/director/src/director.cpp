// The Director's frame side: handovers, the hold pose, utterance-done and underrun events
// (director.h).

#include "signcom/director/director.h"

#include <algorithm>
#include <cassert>

namespace signcom::director {

ipc::Event Event::view() const {
  ipc::Event e;
  e.kind = kind;
  e.utterance = utterance;
  e.sign_index = sign_index;
  e.gloss = gloss;
  e.reason = reason;
  e.received_ns = received_ns;
  e.planned_ns = planned_ns;
  e.shown_ns = shown_ns;
  e.count = count;
  e.message = message;
  return e;
}

Director::Director(const plan::Planner& planner, DirectorConfig config)
    : planner_(planner), config_(std::move(config)), settings_(config_.settings) {
  assert(config_.clock != nullptr && config_.fps > 0.0);
  last_rotations_.assign(planner.pack().skeleton().joint_count(), glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
}

void Director::done(const Utterance& u, ipc::DoneReason reason, std::vector<Output>& out) const {
  Event e;
  e.kind = ipc::EventKind::utterance_done;
  e.utterance = u.id;
  e.reason = reason;
  e.received_ns = u.received_ns;
  e.planned_ns = u.planned_ns;
  e.shown_ns = last_shown_ns_;
  out.emplace_back(std::move(e));
}

std::optional<anim::Timeline> Director::begin_frame(std::vector<Output>& out) {
  // A queued utterance about to take over: its first fragments again, in case they were evicted
  // while it waited.
  if (!pending_.empty() && !pending_.front().prefetched_near && pending_.front().timeline && !handover_ &&
      (!current_ || current_->times.empty() ||
       current_->times.back().end - last_time_ <= pending_.front().timeline->options().prefetch_ahead)) {
    pending_.front().prefetched_near = true;
    prefetch_start(pending_.front(), out);
  }
  // The next queued utterance takes over once the playing one's last sign has ended.
  if (!handover_ && !pending_.empty() && (!current_ || current_->next_end == current_->times.size())) {
    if (current_) done(*current_, ipc::DoneReason::finished, out);
    current_.reset();
    handover_.emplace(Handover{std::move(pending_.front())});
    pending_.pop_front();
  }
  if (!handover_) return std::nullopt;
  std::optional<Utterance> to = std::move(handover_->to);
  handover_.reset();
  auto tl = handover_timeline(to);
  if (!tl) {
    Event e;
    e.kind = ipc::EventKind::error;
    e.utterance = to ? to->id : 0;
    e.message = "cannot build the timeline: " + tl.error().to_string();
    out.emplace_back(std::move(e));
    return std::nullopt;
  }
  current_ = std::move(to);
  return std::move(*tl);
}

Result<anim::Timeline> Director::handover_timeline(std::optional<Utterance>& to) {
  static const plan::Plan kIdle;
  Result<anim::Timeline> tl = to && to->timeline ? Result<anim::Timeline>(std::move(*to->timeline))
                                                 : planner_.build_timeline(to ? to->plan : kIdle);
  if (to) to->timeline.reset();
  if (!tl || !have_pose_) return tl;
  anim::KeyPose key;
  key.time = 0.0;
  key.joints.reserve(last_rotations_.size());
  for (std::size_t j = 0; j < last_rotations_.size(); ++j)
    key.joints.push_back({static_cast<std::uint16_t>(j), last_rotations_[j]});
  anim::KeyframeParams kp;
  kp.keys.push_back(std::move(key));
  anim::ControllerSpec hold;
  hold.label = "handover/hold";
  hold.parts = static_cast<PartMask>(kAllPartsMask & ~part_bit(BodyPart::Face));
  hold.start = 0.0;
  hold.duration = kHandoverFade;
  hold.fade_out = kHandoverFade;
  hold.priority = kHoldPriority;
  hold.params = std::move(kp);
  if (auto r = tl->add_controller(anim::Timeline::kRoot, std::move(hold)); !r)
    return std::unexpected(r.error());
  return tl;
}

void Director::frame_shown(const ShownFrame& frame, std::vector<Output>& out) {
  const std::size_t n = std::min(last_rotations_.size(), frame.rotations.size());
  std::copy_n(frame.rotations.begin(), n, last_rotations_.begin());
  have_pose_ = true;
  last_time_ = frame.time;
  last_shown_ns_ = frame.shown_ns;
  if (current_) {
    emit_sign_events(*current_, frame.time, frame.shown_ns, out);
    if (frame.time >= current_->plan.duration) {
      done(*current_, ipc::DoneReason::finished, out);
      current_.reset();
    }
  }
  if (!stream_underruns_) stream_underruns_ = frame.stream_underruns;
  if (frame.stream_underruns != *stream_underruns_) {
    stream_underruns_ = frame.stream_underruns;
    ++underrun_frames_;
  }
  if (underrun_frames_ > 0 &&
      static_cast<double>(frame.shown_ns - last_underrun_event_ns_) >= kUnderrunEventPeriod * 1e9) {
    Event e;
    e.kind = ipc::EventKind::underrun;
    e.utterance = current_ ? current_->id : 0;
    e.count = underrun_frames_;
    e.shown_ns = frame.shown_ns;
    e.message = "motion data not decoded in time; the last pose was held";
    out.emplace_back(std::move(e));
    underrun_frames_ = 0;
    last_underrun_event_ns_ = frame.shown_ns;
  }
}

}  // namespace signcom::director
