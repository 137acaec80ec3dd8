// When a sign starts and ends on screen: one rule for the events and for the latency probe's
// marker decision (director.h).

#include "signcom/director/director.h"

namespace signcom::director {

std::optional<ipc::EventKind> Director::next_sign_event(const Utterance& u, double t, std::size_t& start,
                                                        std::size_t& end) {
  if (end < start) {
    if (!(t >= u.times[end].end)) return std::nullopt;
    ++end;
    return ipc::EventKind::sign_end;
  }
  if (start >= u.times.size()) return std::nullopt;
  const plan::PlannedSign& p = u.plan.signs[start];
  // Its first controller takes weight just after its start (a fade in), at its start without one.
  const double v = u.times[start].visible;
  if (!(t > v || (p.transition_in <= 0.0 && t >= v))) return std::nullopt;
  ++start;
  return ipc::EventKind::sign_start;
}

std::optional<Director::SignRef> Director::sign_starting(double t) const {
  if (!current_) return std::nullopt;
  std::size_t start = current_->next_start, end = current_->next_end;
  while (auto kind = next_sign_event(*current_, t, start, end))
    if (*kind == ipc::EventKind::sign_start) return SignRef{current_->id, start - 1};
  return std::nullopt;
}

void Director::emit_sign_events(Utterance& u, double t, std::int64_t shown_ns,
                                std::vector<Output>& out) const {
  while (auto kind = next_sign_event(u, t, u.next_start, u.next_end)) {
    const std::size_t i = *kind == ipc::EventKind::sign_end ? u.next_end - 1 : u.next_start - 1;
    Event e;
    e.kind = *kind;
    e.utterance = u.id;
    e.sign_index = static_cast<std::int32_t>(i);
    e.gloss = u.plan.signs[i].gloss;
    e.received_ns = u.received_ns;
    e.planned_ns = u.planned_ns;
    e.shown_ns = shown_ns;
    out.emplace_back(std::move(e));
  }
}

}  // namespace signcom::director
