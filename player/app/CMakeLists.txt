# signcom-player: the executable (src/main.cpp) over signcom::app (options, frame loop, session),
# which tests link to run the loop in-process. The renderer plugs in as the FrameSink
# (frame_sink.h), the socket as the server and the Director the frame loop drives (frame_loop.h).
signcom_library(NAME app
  SOURCES src/options.cpp src/frame_loop.cpp src/player.cpp
  PUBLIC_DEPS signcom::plan signcom::stream signcom::anim signcom::core
  PRIVATE_DEPS signcom::platform signcom::face nlohmann_json::nlohmann_json)
# The configuration file (--config, --print-config; signcom/app/config.h) and its settings table.
target_sources(signcom_app PRIVATE src/config.cpp)
target_link_libraries(signcom_app PRIVATE tomlplusplus::tomlplusplus)
# The pack played without --pack (signcom/app/pack_search.h): the installed default pack, then the
# checkout's build/demo/sample.scpk.
target_sources(signcom_app PRIVATE src/pack_search.cpp)
set_source_files_properties(src/pack_search.cpp PROPERTIES
  COMPILE_DEFINITIONS "SIGNCOM_INSTALL_PREFIX=\"${CMAKE_INSTALL_PREFIX}\"")
# Rendering sink (render_sink.h): the GL one where signcom::render was built, else a stub that
# refuses every display but none.
target_sources(signcom_app PRIVATE src/render_run.cpp)
if(TARGET signcom::render)
  target_sources(signcom_app PRIVATE src/render_sink.cpp)
  target_link_libraries(signcom_app PRIVATE signcom::render signcom::platform signcom::face)
  set_source_files_properties(src/render_sink.cpp PROPERTIES
    COMPILE_DEFINITIONS "SIGNCOM_INSTALL_PREFIX=\"${CMAKE_INSTALL_PREFIX}\"")
else()
  target_sources(signcom_app PRIVATE src/render_sink_none.cpp)
endif()
add_executable(signcom-player src/main.cpp)
target_link_libraries(signcom-player PRIVATE signcom::app signcom::latency)
signcom_warnings(signcom-player)
# The recognizer socket (--socket, src/socket_session.h): the server and the Director the frame
# loop drives.
target_sources(signcom_app PRIVATE src/socket_session.cpp)
target_link_libraries(signcom_app PUBLIC signcom::director PRIVATE signcom::ipc)
# The latency probe (--probe-log, src/probe_run.h, docs/latency.md).
target_sources(signcom_app PRIVATE src/probe_run.cpp)
target_link_libraries(signcom_app PRIVATE signcom::latency signcom::platform)
# The internal watchdog (--watchdog-timeout, src/watchdog.h, docs/reliability.md).
target_sources(signcom_app PRIVATE src/watchdog.cpp)
# The programs `make demo` runs (scripts/demo.sh) and nothing else: the player, the dbtool and, where
# the renderer was built, signcom-render-check (demo.sh renders only where it exists). `make demo`
# builds this target with tests and benchmarks off, so that it needs neither GoogleTest nor Google
# Benchmark; `make build` / `make test` build everything.
add_custom_target(signcom_demo_programs)
add_dependencies(signcom_demo_programs signcom-player signcom-dbtool)
if(TARGET signcom-render-check)
  add_dependencies(signcom_demo_programs signcom-render-check)
endif()
