#include "stand_in_planner.h"

#include <algorithm>

#include "signcom/platform/clock.h"

namespace signcom::ipc::test {

StandInPlanner::StandInPlanner(std::int64_t sign_ns) : sign_ns_(sign_ns) {
  glosses_ = {{"MOI", 3}, {"DEMANDER", 2}, {"AMI", 4}, {"BONJOUR", 1}};
  for (char c = 'A'; c <= 'Z'; ++c) glosses_.emplace(std::string(1, c), 1);
}

Result<PlanSummary> StandInPlanner::plan(const SayRequest& request) {
  PlanSummary p;
  std::int64_t t = 0;
  auto add = [&](const std::string& gloss, bool spelt, double speed, std::uint32_t repeat) {
    PlannedSign s;
    s.gloss = gloss;
    s.fingerspelled = spelt;
    s.sequence = static_cast<std::uint32_t>(std::distance(glosses_.begin(), glosses_.find(gloss)));
    s.frame_in = 10;
    s.frame_out = 60;
    s.start_offset_ns = t;
    s.duration_ns = static_cast<std::int64_t>(static_cast<double>(sign_ns_) / (speed * speed_)) * repeat;
    t += s.duration_ns;
    p.signs.push_back(std::move(s));
  };
  for (std::size_t i = 0; i < request.glosses.size(); ++i) {
    const SayItem& item = request.glosses[i];
    if (glosses_.contains(item.gloss)) {
      add(item.gloss, false, item.speed, item.repeat);
      continue;
    }
    const bool spellable = std::ranges::all_of(item.gloss, [](char c) { return c >= 'A' && c <= 'Z'; });
    if (!request.fingerspell || !spellable) {
      return fail(ErrorCode::not_found, "glosses[" + std::to_string(i) + "]",
                  "unknown gloss '" + item.gloss + "'" +
                      (request.fingerspell ? " (cannot be fingerspelled: letters A-Z only)" : ""));
    }
    p.fingerspelled_words.push_back(item.gloss);
    for (char c : item.gloss) add(std::string(1, c), true, item.speed, 1);
  }
  p.expected_duration_ns = t;
  p.planned_ns = platform::monotonic_ns();
  p.expected_start_ns = p.planned_ns;
  return p;
}

Result<PlanSummary> StandInPlanner::say(const SayRequest& request) {
  requests.push_back(request);
  auto p = plan(request);
  if (!p) return p;
  p->utterance = next_id_++;
  const std::int64_t now = platform::monotonic_ns();
  if (request.priority == Priority::interrupt) {
    while (!queue_.empty()) {
      finish(queue_.front(), DoneReason::cancelled, now);
      queue_.pop_front();
    }
  }
  queue_.push_back(Utterance{*p, request.received_ns});
  return p;
}

Result<PlanSummary> StandInPlanner::replace(UtteranceId utterance, const SayRequest& request) {
  auto it = std::ranges::find_if(queue_, [&](const Utterance& u) { return u.plan.utterance == utterance; });
  if (it == queue_.end()) {
    return fail(ErrorCode::not_found, "utterance",
                "no pending or playing utterance " + std::to_string(utterance));
  }
  requests.push_back(request);
  auto p = plan(request);
  if (!p) return p;
  p->utterance = next_id_++;
  finish(*it, DoneReason::replaced, platform::monotonic_ns());
  *it = Utterance{*p, request.received_ns};
  return p;
}

Result<std::vector<UtteranceId>> StandInPlanner::cancel(std::optional<UtteranceId> utterance) {
  std::vector<UtteranceId> done;
  const std::int64_t now = platform::monotonic_ns();
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (!utterance || it->plan.utterance == *utterance) {
      done.push_back(it->plan.utterance);
      finish(*it, DoneReason::cancelled, now);
      it = queue_.erase(it);
    } else {
      ++it;
    }
  }
  if (utterance && done.empty()) {
    return fail(ErrorCode::not_found, "utterance",
                "no pending or playing utterance " + std::to_string(*utterance));
  }
  return done;
}

Result<std::vector<GlossCount>> StandInPlanner::list_glosses() {
  std::vector<GlossCount> out;
  for (const auto& [g, n] : glosses_) out.push_back({g, n});
  return out;
}

Result<PropertyValue> StandInPlanner::get_property(Property property) {
  switch (property) {
    // Built in place (not from a temporary PropertyValue): g++ 12 with -fsanitize=address at -O2
    // warns that the temporary's string member may be used uninitialized (a false positive).
    case Property::speed:
      return Result<PropertyValue>(std::in_place, std::in_place_type<double>, speed_);
    case Property::camera:
      return Result<PropertyValue>(std::in_place, std::in_place_type<std::string>, camera_);
    case Property::idle:
      return Result<PropertyValue>(std::in_place, std::in_place_type<bool>, idle_);
    case Property::gaze:
      return Result<PropertyValue>(gaze_);
  }
  return fail(ErrorCode::not_found, "property", "unknown");
}

Result<void> StandInPlanner::set_property(Property property, const PropertyValue& value) {
  switch (property) {
    case Property::speed:
      speed_ = std::get<double>(value);
      break;
    case Property::camera: {
      const auto& name = std::get<std::string>(value);
      if (name != "front" && name != "side" && name != "close") {
        return fail(ErrorCode::not_found, "value",
                    "unknown camera preset '" + name + "'; expected front, side or close");
      }
      camera_ = name;
      break;
    }
    case Property::idle:
      idle_ = std::get<bool>(value);
      break;
    case Property::gaze:
      gaze_ = value;
      break;
  }
  return {};
}

void StandInPlanner::serve(Server& server) {
  while (const Incoming* in = server.next_request()) {
    auto reply = [&](auto&& result, auto&& to_json) {
      if (result) {
        server.reply(in->client, in->request_id, to_json(*result));
      } else {
        server.reply_error(in->client, in->request_id, result.error());
      }
    };
    auto plan_reply = [&](const Result<PlanSummary>& plan, std::int64_t received_ns) {
      reply(plan, [](const PlanSummary& p) { return plan_json(p); });
      if (plan) server.publish_accepted(*plan, received_ns, in->request_id);
    };
    const Command& command = *in->command;
    if (const auto* c = std::get_if<SayCommand>(&command)) {
      plan_reply(say(c->say), c->say.received_ns);
    } else if (const auto* r = std::get_if<ReplaceCommand>(&command)) {
      plan_reply(replace(r->utterance, r->say), r->say.received_ns);
    } else if (const auto* k = std::get_if<CancelCommand>(&command)) {
      reply(cancel(k->utterance), [](const std::vector<UtteranceId>& ids) {
        std::string data = "{\"cancelled\":[";
        for (std::size_t i = 0; i < ids.size(); ++i) data += (i ? "," : "") + std::to_string(ids[i]);
        return data + "]}";
      });
    } else if (std::holds_alternative<ListGlossesCommand>(command)) {
      reply(list_glosses(), [](const std::vector<GlossCount>& g) { return gloss_counts_json(g); });
    } else if (const auto* g = std::get_if<GetCommand>(&command)) {
      reply(get_property(g->property), [&](const PropertyValue& v) { return property_json(g->property, v); });
    } else if (const auto* st = std::get_if<SetCommand>(&command)) {
      auto done = set_property(st->property, st->value);
      if (done) {
        server.reply(in->client, in->request_id, property_json(st->property, st->value));
      } else {
        server.reply_error(in->client, in->request_id, done.error());
      }
    } else if (std::holds_alternative<StatsCommand>(command)) {
      server.reply(in->client, in->request_id, stats_json(server.stats(), server.client_count(), "{}"));
    }
  }
}

void StandInPlanner::finish(Utterance& u, DoneReason reason, std::int64_t now_ns) {
  if (server_ == nullptr) return;
  Event e;
  e.kind = EventKind::utterance_done;
  e.utterance = u.plan.utterance;
  e.reason = reason;
  e.received_ns = u.received_ns;
  e.planned_ns = u.plan.planned_ns;
  e.shown_ns = now_ns;
  server_->publish(e);
}

void StandInPlanner::advance(std::int64_t now_ns) {
  while (!queue_.empty()) {
    Utterance& u = queue_.front();
    if (u.start_ns < 0) u.start_ns = now_ns;
    if (u.next >= u.plan.signs.size()) {
      finish(u, DoneReason::finished, now_ns);
      queue_.pop_front();
      continue;
    }
    const PlannedSign& s = u.plan.signs[u.next];
    Event e;
    e.utterance = u.plan.utterance;
    e.sign_index = static_cast<std::int32_t>(u.next);
    e.gloss = s.gloss;
    e.received_ns = u.received_ns;
    e.planned_ns = u.plan.planned_ns;
    e.shown_ns = now_ns;
    if (!u.in_sign) {
      e.kind = EventKind::sign_start;
      u.in_sign = true;
      if (server_ != nullptr) server_->publish(e);
    }
    if (now_ns - u.start_ns < s.start_offset_ns + s.duration_ns) return;  // the sign still plays
    e.kind = EventKind::sign_end;
    u.in_sign = false;
    ++u.next;
    if (server_ != nullptr) server_->publish(e);
  }
}

}  // namespace signcom::ipc::test
