# signcom::latency: the probe log (format in docs/latency.md), the player-side probe, the camera
# marker detector and the report (statistics, CSV, JSON, histogram PNG); signcom-latency-report.
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)
signcom_library(NAME latency
  SOURCES src/probe_log.cpp src/probe.cpp src/marker_detector.cpp src/report.cpp src/raster.cpp src/report_main.cpp
  PUBLIC_DEPS signcom::core signcom::platform
  PRIVATE_DEPS PNG::PNG nlohmann_json::nlohmann_json)

add_executable(signcom-latency-report src/report_tool.cpp)
target_link_libraries(signcom-latency-report PRIVATE signcom::latency)
signcom_warnings(signcom-latency-report)
