# signcom-player: options, the executable end to end (--display none) on the sample pack built by
# the real signcom-dbtool, errors, no allocation in the frame loop (counting operator new).
signcom_test(NAME test_app SOURCES test_app.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::app signcom::plan signcom::stream nlohmann_json::nlohmann_json)
target_compile_definitions(test_app PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>"
                                            SIGNCOM_PLAYER="$<TARGET_FILE:signcom-player>"
                                            SIGNCOM_SAMPLE_PACK_NAME="app_sample.scpk")
add_dependencies(test_app signcom-dbtool signcom-player)
include(${CMAKE_CURRENT_SOURCE_DIR}/test_app_render.cmake)
add_test(NAME ipc_player_socket COMMAND ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python ${PROJECT_SOURCE_DIR}/tests/python/ipc_player_socket.py $<TARGET_FILE:signcom-dbtool> $<TARGET_FILE:signcom-player> ${PROJECT_SOURCE_DIR}/assets/corpus/corpus.toml ${PROJECT_SOURCE_DIR}/player/clients/python ${CMAKE_CURRENT_BINARY_DIR}/ipc_player_socket)
# Every socket property has its effect, seen in the rendered frames (headless, y4m): idle, camera,
# gaze (tests/python/ipc_player_properties.py).
if(TARGET signcom::render)
  add_test(NAME ipc_player_properties COMMAND ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/python/ipc_player_properties.py $<TARGET_FILE:signcom-dbtool>
           $<TARGET_FILE:signcom-player> ${PROJECT_SOURCE_DIR}/assets/corpus/corpus.toml
           ${PROJECT_SOURCE_DIR}/player/clients/python ${CMAKE_CURRENT_BINARY_DIR}/ipc_player_properties)
  set_tests_properties(ipc_player_properties PROPERTIES TIMEOUT 180 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
signcom_test(NAME test_app_socket SOURCES test_app_socket.cpp LIBS signcom::app signcom::ipc signcom::plan)
# The configuration file: TOML onto PlayerOptions, flags over it, file:line:col errors, --print-config
# round trip, the packaged conffile equal to the defaults.
signcom_test(NAME test_config SOURCES test_config.cpp LIBS signcom::app)
target_compile_definitions(test_config PRIVATE SIGNCOM_PLAYER="$<TARGET_FILE:signcom-player>")
add_dependencies(test_config signcom-player)
include(${CMAKE_CURRENT_SOURCE_DIR}/test_app_probe.cmake)
# The socket with the real player: a short flood (2.5 s of 10,000 malformed lines/s beside
# a good client: functional checks only) and the peer allow-list / client cap. The full measurement:
# tests/bench/bench_ipc_socket.py flood|latency (scripts/bench.sh).
foreach(_mode flood peers)
  add_test(NAME ipc_socket_${_mode}
    COMMAND ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python ${PROJECT_SOURCE_DIR}/tests/bench/bench_ipc_socket.py ${_mode}
            --check --player $<TARGET_FILE:signcom-player> --dbtool $<TARGET_FILE:signcom-dbtool>
            --work ${CMAKE_CURRENT_BINARY_DIR}/ipc_socket_${_mode})
  set_tests_properties(ipc_socket_${_mode} PROPERTIES TIMEOUT 120)
endforeach()
# The socket's prefetch of accepted plans on the simulated clock (sample pack by the real dbtool).
signcom_test(NAME test_app_socket_prefetch SOURCES test_app_socket_prefetch.cpp
  LIBS signcom::app signcom::ipc signcom::plan signcom::stream signcom::platform)
target_compile_definitions(test_app_socket_prefetch PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>"
                                                            SIGNCOM_SAMPLE_PACK_NAME="app_socket_prefetch.scpk")
add_dependencies(test_app_socket_prefetch signcom-dbtool)
# Bounded per-frame timing storage (frame_times.h) for day-long sessions.
signcom_test(NAME test_frame_times SOURCES test_frame_times.cpp LIBS signcom::app)
# The pack played without --pack (pack_search.h): the search on made-up trees and the real player
# copied into a made-up checkout, with and without its build/demo/sample.scpk.
signcom_test(NAME test_pack_search SOURCES test_pack_search.cpp LIBS signcom::app)
target_compile_definitions(test_pack_search PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>"
                                                    SIGNCOM_PLAYER="$<TARGET_FILE:signcom-player>"
                                                    SIGNCOM_SAMPLE_PACK_NAME="pack_search_sample.scpk"
                                                    SIGNCOM_INSTALL_PREFIX="${CMAKE_INSTALL_PREFIX}")
add_dependencies(test_pack_search signcom-dbtool signcom-player)
# --help: the pack, what to sign and where to show it before the other options.
signcom_test(NAME test_usage SOURCES test_usage.cpp LIBS signcom::app)
target_compile_definitions(test_usage PRIVATE SIGNCOM_PLAYER="$<TARGET_FILE:signcom-player>")
add_dependencies(test_usage signcom-player)
