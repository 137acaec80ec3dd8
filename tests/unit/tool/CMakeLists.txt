# The real signcom-dbtool binary, run as a user would, its JSON read back.
signcom_test(NAME test_dbtool_cli SOURCES test_dbtool_cli.cpp
  LIBS signcom::import signcom::pack nlohmann_json::nlohmann_json)
target_compile_definitions(test_dbtool_cli PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>")
add_dependencies(test_dbtool_cli signcom-dbtool)
