#include "signcom/plan/plan_json.h"

#include <nlohmann/json.hpp>

namespace signcom::plan {

std::string plan_to_json(const Plan& plan, const Planner& planner) {
  using nlohmann::json;
  json signs = json::array();
  for (const PlannedSign& p : plan.signs) {
    const Occurrence& o = *p.occurrence;
    json ids = json::array();
    for (std::uint32_t k = 0; k < o.motion_count; ++k) ids.push_back(o.motion_first + k);
    json s = {{"gloss", p.gloss},
              {"fingerspelled", p.fingerspelled},
              {"request", p.request},
              {"motion_ids", ids},
              {"sequence", o.sequence},
              {"sequence_name", planner.pack().sequences()[o.sequence].name},
              {"frame_in", o.frame_in},
              {"frame_out", o.frame_out},
              {"instance", o.instance},
              {"reverse", p.reverse},
              {"speed", p.speed},
              {"trim_in_s", p.trim_in},
              {"trim_out_s", p.trim_out},
              {"start_s", p.start},
              {"end_s", p.end},
              {"transition_s", p.transition_in},
              {"pause_before_s", p.pause_before},
              {"join_cost", p.join_cost}};
    s["location"] = p.location ? json::array({p.location->x, p.location->y, p.location->z}) : json(nullptr);
    signs.push_back(std::move(s));
  }
  json nm = json::array();
  for (const NonManual& n : plan.nonmanuals) {
    json e = {{"kind", n.kind == NonManual::Kind::question ? "question" : "negation"},
              {"start_s", n.start},
              {"end_s", n.end}};
    if (n.occurrence) {
      e["sequence"] = n.occurrence->sequence;
      e["frame_in"] = n.occurrence->frame_in;
      e["frame_out"] = n.occurrence->frame_out;
    } else {
      e["keyframed"] = true;
    }
    nm.push_back(std::move(e));
  }
  const json j = {{"duration_s", plan.duration},
                  {"total_cost", plan.total_cost},
                  {"fingerspelled", plan.fingerspelled},
                  {"signs", signs},
                  {"nonmanuals", nm}};
  return j.dump(2);
}

}  // namespace signcom::plan
