// The Director's requests: say, replace, cancel, list_glosses, get and set (director.h).

#include <algorithm>
#include <cmath>

#include "signcom/director/director.h"
#include "signcom/ipc/protocol.h"

namespace signcom::director {

std::int64_t to_ns(double seconds) {
  return static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

Result<plan::Utterance> to_utterance(const ipc::SayRequest& request, double speed_multiplier) {
  plan::Utterance u;
  u.signs.reserve(request.glosses.size());
  for (std::size_t i = 0; i < request.glosses.size(); ++i) {
    const ipc::SayItem& item = request.glosses[i];
    plan::SignRequest r;
    r.gloss = item.gloss;
    r.reverse = item.reverse;
    r.speed = item.speed * speed_multiplier;
    r.repeat = item.repeat;
    r.where = "glosses[" + std::to_string(i) + "]";
    if (item.location) {
      if (item.location->position) {
        const auto& p = *item.location->position;
        // Socket: metres, x to the avatar's right. Model space: cm, x toward the signer's left.
        r.location = glm::vec3(static_cast<float>(-100.0 * p[0]), static_cast<float>(100.0 * p[1]),
                               static_cast<float>(100.0 * p[2]));
      } else {
        const auto locus = plan::locus_position(item.location->name);
        if (!locus)
          return fail(ErrorCode::not_found, r.where + ".location",
                      "unknown locus '" + item.location->name +
                          "'; expected left, right, centre, center, up, down, far or near");
        r.location = *locus;
      }
    }
    u.signs.push_back(std::move(r));
  }
  u.clauses.push_back(
      plan::Clause{0, static_cast<std::uint32_t>(u.signs.size()), plan::ClauseKind::statement});
  return u;
}

Result<Director::Utterance> Director::make_utterance(const ipc::SayRequest& request) {
  auto u = to_utterance(request, settings_.speed);
  if (!u) return std::unexpected(u.error());
  plan::PlanOptions po;
  po.fingerspell = request.fingerspell;
  auto p = planner_.plan(*u, po);
  if (!p) return std::unexpected(p.error());
  Utterance out;
  out.id = next_id_++;
  out.received_ns = request.received_ns;
  out.plan = std::move(*p);
  out.times.reserve(out.plan.signs.size());
  for (const plan::PlannedSign& s : out.plan.signs) out.times.push_back({s.start - s.transition_in, s.end});
  out.planned_ns = config_.clock();
  auto tl = planner_.build_timeline(out.plan);
  if (!tl) return std::unexpected(tl.error());
  out.timeline.emplace(std::move(*tl));
  return out;
}

void Director::prefetch_start(const Utterance& u, std::vector<Output>& out) const {
  if (!u.timeline || !config_.prefetch_accepted) return;
  const anim::Timeline& tl = *u.timeline;
  const double ahead = tl.options().prefetch_ahead;
  for (std::size_t i = 0; i < tl.controller_count(); ++i) {
    const anim::ControllerInfo c = tl.controller(static_cast<anim::ControllerId>(i));
    const auto* p = c.spec ? std::get_if<anim::PlaybackParams>(&c.spec->params) : nullptr;
    if (p && c.start <= ahead)
      out.emplace_back(Prefetch{p->motion.sequence, p->motion.frame_in, p->motion.frame_out, c.spec->parts});
  }
}

ipc::PlanSummary Director::summary(const Utterance& u, std::int64_t expected_start_ns) const {
  ipc::PlanSummary s;
  s.utterance = u.id;
  s.signs.reserve(u.plan.signs.size());
  for (std::size_t i = 0; i < u.plan.signs.size(); ++i) {
    const plan::PlannedSign& p = u.plan.signs[i];
    ipc::PlannedSign q;
    q.gloss = p.gloss;
    q.fingerspelled = p.fingerspelled;
    if (p.occurrence) {
      q.sequence = p.occurrence->sequence;
      q.frame_in = p.occurrence->frame_in;
      q.frame_out = p.occurrence->frame_out;
    }
    q.start_offset_ns = to_ns(u.times[i].visible);
    q.duration_ns = to_ns(u.times[i].end - u.times[i].visible);
    s.signs.push_back(std::move(q));
  }
  s.fingerspelled_words = u.plan.fingerspelled;
  s.expected_duration_ns = to_ns(u.plan.duration);
  s.expected_start_ns = expected_start_ns + (u.times.empty() ? 0 : to_ns(u.times[0].visible));
  s.planned_ns = u.planned_ns;
  return s;
}

double Director::queued_seconds() const {
  double total = 0.0;
  auto last_end = [](const Utterance& u) { return u.times.empty() ? 0.0 : u.times.back().end; };
  if (current_) total += std::max(0.0, last_end(*current_) - last_time_);
  if (handover_ && handover_->to) total += last_end(*handover_->to);
  for (const Utterance& u : pending_) total += last_end(u);
  return total;
}

Result<ipc::PlanSummary> Director::say(const ipc::SayRequest& request, std::vector<Output>& out) {
  auto u = make_utterance(request);
  if (!u) return std::unexpected(u.error());
  prefetch_start(*u, out);
  const std::int64_t now = config_.clock();
  if (request.priority == ipc::Priority::interrupt) {
    for (const Utterance& p : pending_) done(p, ipc::DoneReason::cancelled, out);
    pending_.clear();
    if (handover_ && handover_->to) done(*handover_->to, ipc::DoneReason::cancelled, out);
    if (current_) done(*current_, ipc::DoneReason::cancelled, out);
    current_.reset();
    const ipc::PlanSummary s = summary(*u, now);
    handover_.emplace(Handover{std::move(*u)});
    return s;
  }
  const ipc::PlanSummary s = summary(*u, now + to_ns(queued_seconds()));
  pending_.push_back(std::move(*u));
  return s;
}

Result<ipc::PlanSummary> Director::replace(ipc::UtteranceId utterance, const ipc::SayRequest& request,
                                           std::vector<Output>& out) {
  auto match = [utterance](const Utterance& u) { return u.id == utterance; };
  const auto it = std::find_if(pending_.begin(), pending_.end(), match);
  const bool playing = current_ && current_->id == utterance;
  const bool taking_over = handover_ && handover_->to && handover_->to->id == utterance;
  if (!playing && !taking_over && it == pending_.end())
    return fail(ErrorCode::not_found, "utterance",
                "utterance " + std::to_string(utterance) + " is neither pending nor playing");
  auto u = make_utterance(request);
  if (!u) return std::unexpected(u.error());
  prefetch_start(*u, out);
  const std::int64_t now = config_.clock();
  if (playing || taking_over) {
    done(playing ? *current_ : *handover_->to, ipc::DoneReason::replaced, out);
    current_.reset();
    const ipc::PlanSummary s = summary(*u, now);
    handover_.emplace(Handover{std::move(*u)});
    return s;
  }
  done(*it, ipc::DoneReason::replaced, out);
  *it = std::move(*u);
  return summary(*it, now + to_ns(queued_seconds()));
}

Result<std::vector<ipc::UtteranceId>> Director::cancel(std::optional<ipc::UtteranceId> utterance,
                                                       std::vector<Output>& out) {
  std::vector<ipc::UtteranceId> ids;
  // What plays (or was about to) blends to idle.
  auto cancel_shown = [&](std::optional<Utterance>& u) {
    if (!u || (utterance && u->id != *utterance)) return;
    ids.push_back(u->id);
    done(*u, ipc::DoneReason::cancelled, out);
    u.reset();
    if (!handover_) handover_.emplace();
  };
  cancel_shown(current_);
  if (handover_) cancel_shown(handover_->to);
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (!utterance || it->id == *utterance) {
      ids.push_back(it->id);
      done(*it, ipc::DoneReason::cancelled, out);
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  if (utterance && ids.empty())
    return fail(ErrorCode::not_found, "utterance",
                "utterance " + std::to_string(*utterance) + " is neither pending nor playing");
  return ids;
}

Result<ipc::PropertyValue> Director::get_property(ipc::Property property) const {
  switch (property) {
    case ipc::Property::speed:
      return ipc::PropertyValue(settings_.speed);
    case ipc::Property::camera:
      return ipc::PropertyValue(settings_.camera);
    case ipc::Property::idle:
      return ipc::PropertyValue(settings_.idle);
    case ipc::Property::gaze:
      if (settings_.gaze == Gaze::viewer) return ipc::PropertyValue(std::string(ipc::kGazeViewer));
      return ipc::PropertyValue(settings_.gaze == Gaze::generated);
  }
  return fail(ErrorCode::bad_value, "property", "unknown property");
}

Result<void> Director::set_property(ipc::Property property, const ipc::PropertyValue& value) {
  switch (property) {
    case ipc::Property::speed:
      if (const double* v = std::get_if<double>(&value)) {
        settings_.speed = *v;
        return {};
      }
      break;
    case ipc::Property::camera:
      if (const std::string* v = std::get_if<std::string>(&value)) {
        if (std::find(std::begin(kCameraPresets), std::end(kCameraPresets), *v) == std::end(kCameraPresets))
          return fail(ErrorCode::not_found, "value",
                      "unknown camera preset '" + *v + "'; expected upper_body, face or full_body");
        settings_.camera = *v;
        return {};
      }
      break;
    case ipc::Property::idle:
      if (const bool* v = std::get_if<bool>(&value)) {
        settings_.idle = *v;
        return {};
      }
      break;
    case ipc::Property::gaze:
      if (const bool* v = std::get_if<bool>(&value)) {
        settings_.gaze = *v ? Gaze::generated : Gaze::off;
        return {};
      }
      if (const std::string* v = std::get_if<std::string>(&value); v && *v == ipc::kGazeViewer) {
        settings_.gaze = Gaze::viewer;
        return {};
      }
      break;
  }
  return fail(ErrorCode::bad_value, "value",
              "wrong type for property " + std::string(ipc::to_string(property)));
}

namespace {

// The prefetch ranges go out first: the caller asks the streamer before it encodes the reply.
void take_prefetches(const std::vector<Output>& from, std::vector<Output>& out) {
  for (const Output& o : from)
    if (std::holds_alternative<Prefetch>(o)) out.push_back(o);
}

}  // namespace

bool Director::handle(const ipc::Incoming& request, std::vector<Output>& out) {
  if (!request.command) return false;
  Reply reply{request.client, request.request_id, {}, std::nullopt};
  auto answer = [&](auto&& result, auto&& to_json) {
    if (result) {
      reply.data = to_json(*result);
    } else {
      reply.error = result.error();
    }
  };
  // utterance-done events raised by a request follow its reply and its accepted event.
  std::vector<Output> later;
  const ipc::Command& command = *request.command;
  if (const auto* c = std::get_if<ipc::SayCommand>(&command)) {
    auto plan = say(c->say, later);
    take_prefetches(later, out);
    answer(plan, [](const ipc::PlanSummary& s) { return ipc::plan_json(s); });
    out.emplace_back(std::move(reply));
    if (plan) out.emplace_back(Accepted{std::move(*plan), c->say.received_ns, request.request_id});
  } else if (const auto* r = std::get_if<ipc::ReplaceCommand>(&command)) {
    auto plan = replace(r->utterance, r->say, later);
    take_prefetches(later, out);
    answer(plan, [](const ipc::PlanSummary& s) { return ipc::plan_json(s); });
    out.emplace_back(std::move(reply));
    if (plan) out.emplace_back(Accepted{std::move(*plan), r->say.received_ns, request.request_id});
  } else if (const auto* k = std::get_if<ipc::CancelCommand>(&command)) {
    auto ids = cancel(k->utterance, later);
    answer(ids, [](const std::vector<ipc::UtteranceId>& v) {
      std::string data = "{\"cancelled\":[";
      for (std::size_t i = 0; i < v.size(); ++i) data += (i ? "," : "") + std::to_string(v[i]);
      return data + "]}";
    });
    out.emplace_back(std::move(reply));
  } else if (std::holds_alternative<ipc::ListGlossesCommand>(command)) {
    std::vector<ipc::GlossCount> list;
    for (const index::GlossCount& g : planner_.index().list_glosses())
      list.push_back({std::string(g.gloss), g.count});
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.gloss < b.gloss; });
    reply.data = ipc::gloss_counts_json(list);
    out.emplace_back(std::move(reply));
  } else if (const auto* g = std::get_if<ipc::GetCommand>(&command)) {
    answer(get_property(g->property),
           [&](const ipc::PropertyValue& v) { return ipc::property_json(g->property, v); });
    out.emplace_back(std::move(reply));
  } else if (const auto* s = std::get_if<ipc::SetCommand>(&command)) {
    auto set = set_property(s->property, s->value);
    if (set) {
      reply.data = ipc::property_json(s->property, *get_property(s->property));
    } else {
      reply.error = set.error();
    }
    out.emplace_back(std::move(reply));
    if (set) out.emplace_back(SettingChanged{s->property});
  } else {
    return false;
  }
  for (Output& o : later)
    if (!std::holds_alternative<Prefetch>(o)) out.push_back(std::move(o));
  return true;
}

}  // namespace signcom::director
