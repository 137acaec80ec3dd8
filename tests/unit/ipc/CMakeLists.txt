# The socket layer against a stand-in planner: in-process tests on real sockets, a test server for
# real client processes (Python client, socat), and the Python tests that use it.
add_library(signcom_ipc_stand_in STATIC stand_in_planner.cpp)
target_link_libraries(signcom_ipc_stand_in PUBLIC signcom::ipc signcom::platform)
target_include_directories(signcom_ipc_stand_in PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
signcom_warnings(signcom_ipc_stand_in)

signcom_test(NAME test_ipc_protocol SOURCES test_protocol.cpp
  LIBS signcom::ipc nlohmann_json::nlohmann_json)
signcom_test(NAME test_ipc_server SOURCES test_server.cpp
  LIBS signcom_ipc_stand_in nlohmann_json::nlohmann_json)

add_executable(signcom-ipc-echo-server ipc_echo_server.cpp)
target_link_libraries(signcom-ipc-echo-server PRIVATE signcom_ipc_stand_in)
signcom_warnings(signcom-ipc-echo-server)

# Real client processes: the Python client package (standard library only) and socat. Always
# added: the test venv is made by `make test` after the configure step (scripts/test-python-env.sh),
# so a guard on its existence here dropped the test from every fresh clone's run.
set(SIGNCOM_PYTHON ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python)
add_test(NAME ipc_python_client
  COMMAND ${SIGNCOM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/python/ipc_client_test.py
          $<TARGET_FILE:signcom-ipc-echo-server>)
set_tests_properties(ipc_python_client PROPERTIES TIMEOUT 120
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/player/clients/python")

# libFuzzer harness of the message parser: clang only, never in the default build.
if(CMAKE_CXX_COMPILER_ID MATCHES Clang)
  add_executable(fuzz_ipc_message ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_ipc_message.cpp)
  target_compile_options(fuzz_ipc_message PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_ipc_message PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_ipc_message PRIVATE signcom::ipc)
  set_target_properties(fuzz_ipc_message PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
