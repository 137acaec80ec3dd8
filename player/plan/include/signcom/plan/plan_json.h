#pragma once
// A plan as JSON (the player's --plan-json; the socket's plan reply carries the same facts).

#include <string>

#include "signcom/plan/planner.h"

namespace signcom::plan {

// {"duration_s", "total_cost", "fingerspelled": [words], "signs": [{"gloss", "fingerspelled",
//  "request", "motion_ids": [indices into the index's motions], "sequence", "sequence_name",
//  "frame_in", "frame_out", "instance", "reverse", "speed", "trim_in_s", "trim_out_s", "start_s",
//  "end_s", "transition_s", "pause_before_s", "join_cost", "location": [x, y, z] or null}],
//  "nonmanuals": [{"kind", "start_s", "end_s", "sequence", "frame_in", "frame_out"}]}, indented.
std::string plan_to_json(const Plan& plan, const Planner& planner);

}  // namespace signcom::plan
