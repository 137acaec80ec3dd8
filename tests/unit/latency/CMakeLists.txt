# signcom::latency tests, and the GPIO and V4L2 backends of signcom::platform against LD_PRELOAD fakes
# of their uAPIs (tests/fakes): these check our use of the uAPI through unmodified libgpiod 1.6 and
# plain V4L2 ioctls, not a kernel or a driver.
if(NOT TARGET signcom::latency)
  return()
endif()
signcom_test(NAME test_latency SOURCES test_probe_log.cpp test_report.cpp test_probe.cpp
  test_marker_detector.cpp LIBS signcom::latency signcom::platform)
target_include_directories(test_latency PRIVATE ${PROJECT_SOURCE_DIR}/player/latency/src)

# The report tool end to end on a committed log.
add_test(NAME latency_report_tool COMMAND signcom-latency-report
  ${PROJECT_SOURCE_DIR}/tests/data/latency/sim_probe.ndjson --json --png ${CMAKE_CURRENT_BINARY_DIR}/sim.png
  --csv ${CMAKE_CURRENT_BINARY_DIR}/sim.csv)

set(_fakes ${PROJECT_SOURCE_DIR}/tests/fakes)
if(TARGET PkgConfig::LIBGPIOD)
  add_library(signcom_fake_gpiochip SHARED ${_fakes}/fake_gpiochip.cpp)
  target_link_libraries(signcom_fake_gpiochip PRIVATE ${CMAKE_DL_LIBS})
  target_compile_options(signcom_fake_gpiochip PRIVATE -U_FORTIFY_SOURCE)
  signcom_warnings(signcom_fake_gpiochip)
  signcom_test(NAME test_gpiod_fake_gpiochip SOURCES test_gpiod_fake_gpiochip.cpp
    LIBS signcom::platform PkgConfig::LIBGPIOD ${CMAKE_DL_LIBS})
  target_include_directories(test_gpiod_fake_gpiochip PRIVATE ${_fakes})
  add_dependencies(test_gpiod_fake_gpiochip signcom_fake_gpiochip)
  set_tests_properties(test_gpiod_fake_gpiochip PROPERTIES
    ENVIRONMENT "LD_PRELOAD=$<TARGET_FILE:signcom_fake_gpiochip>")

  # A simulated measurement through the probe, the gpiod backend on the fake gpiochip and the
  # camera detector; the report tool must fill every stage from its log.
  add_executable(latency_sim latency_sim.cpp)
  target_link_libraries(latency_sim PRIVATE signcom::latency signcom::platform ${CMAKE_DL_LIBS})
  target_include_directories(latency_sim PRIVATE ${_fakes})
  signcom_warnings(latency_sim)
  add_dependencies(latency_sim signcom_fake_gpiochip)
  add_test(NAME latency_sim_run COMMAND latency_sim ${CMAKE_CURRENT_BINARY_DIR}/sim_run.ndjson 50)
  set_tests_properties(latency_sim_run PROPERTIES
    ENVIRONMENT "LD_PRELOAD=$<TARGET_FILE:signcom_fake_gpiochip>" FIXTURES_SETUP latency_sim)
  add_test(NAME latency_sim_report COMMAND ${CMAKE_COMMAND}
    -DREPORT=$<TARGET_FILE:signcom-latency-report> -DLOG=${CMAKE_CURRENT_BINARY_DIR}/sim_run.ndjson
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_sim_report.cmake)
  set_tests_properties(latency_sim_report PROPERTIES FIXTURES_REQUIRED latency_sim)
endif()

find_package(JPEG)
if(JPEG_FOUND)
  add_library(signcom_fake_v4l2 SHARED ${_fakes}/fake_v4l2.cpp)
  target_link_libraries(signcom_fake_v4l2 PRIVATE JPEG::JPEG ${CMAKE_DL_LIBS})
  target_compile_options(signcom_fake_v4l2 PRIVATE -U_FORTIFY_SOURCE)
  signcom_warnings(signcom_fake_v4l2)
  signcom_test(NAME test_v4l2_fake_capture SOURCES test_v4l2_fake_capture.cpp
    LIBS signcom::latency signcom::platform ${CMAKE_DL_LIBS})
  target_include_directories(test_v4l2_fake_capture PRIVATE ${_fakes})
  add_dependencies(test_v4l2_fake_capture signcom_fake_v4l2)
  set_tests_properties(test_v4l2_fake_capture PROPERTIES
    ENVIRONMENT "LD_PRELOAD=$<TARGET_FILE:signcom_fake_v4l2>")
endif()
