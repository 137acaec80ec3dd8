# signcom-player: options, the executable end to end (--display none) on the sample pack built by
# the real signcom-dbtool, errors, no allocation in the frame loop (counting operator new).
signcom_test(NAME test_app SOURCES test_app.cpp alloc_counter.cpp
  LIBS signcom::app signcom::plan signcom::stream nlohmann_json::nlohmann_json)
target_compile_definitions(test_app PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>"
                                            SIGNCOM_PLAYER="$<TARGET_FILE:signcom-player>"
                                            SIGNCOM_SAMPLE_PACK_NAME="app_sample.scpk")
add_dependencies(test_app signcom-dbtool signcom-player)
