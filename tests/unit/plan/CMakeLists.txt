# The planner: DP vs brute force, story syntax, errors, spelling, reverse, take reproduction and
# the joins of the two stories, on the sample pack built by the real signcom-dbtool.
signcom_test(NAME test_plan SOURCES test_plan.cpp
  LIBS signcom::plan signcom::stream signcom::import signcom::pack signcom::core)
target_compile_definitions(test_plan PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>")
add_dependencies(test_plan signcom-dbtool)
