# signcom-player with the rendering sink (included from CMakeLists.txt; returns at once where
# signcom::render was not built): headless end to end on llvmpipe, snapshot vs bind pose, RobotExpressive.
if(NOT TARGET signcom::render)
  return()
endif()
signcom_test(NAME test_app_render SOURCES test_app_render.cpp
  LIBS signcom::app signcom::render nlohmann_json::nlohmann_json)
target_compile_definitions(test_app_render PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>"
                                                   SIGNCOM_PLAYER="$<TARGET_FILE:signcom-player>"
                                                   SIGNCOM_RENDER_CHECK="$<TARGET_FILE:signcom-render-check>"
                                                   SIGNCOM_SAMPLE_PACK_NAME="app_render_sample.scpk")
add_dependencies(test_app_render signcom-dbtool signcom-player signcom-render-check)
set_tests_properties(test_app_render PROPERTIES ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1")
