# signcom::plan: utterances (story syntax), occurrence features, the planner's dynamic programme
# and the plan -> Timeline builder (docs/planner.md). Pure: no platform or GL header.
signcom_library(NAME plan
  SOURCES src/utterance.cpp src/min_cost_path.cpp src/occurrences.cpp src/planner.cpp
          src/timeline_builder.cpp src/plan_json.cpp
  PUBLIC_DEPS signcom::anim signcom::index signcom::pack signcom::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
