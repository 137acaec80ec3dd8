# Reliability (docs/reliability.md): the watchdog in-process; damaged packs, read errors
# during playback, I/O faults while packing and the watchdog through the real binaries (Python
# drivers run by SIGNCOM_PYTHON, with the fault injector tests/fakes/fault_io.cpp as LD_PRELOAD).
set(SIGNCOM_PYTHON ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python)
set(_here ${CMAKE_CURRENT_SOURCE_DIR})
set(_work ${CMAKE_CURRENT_BINARY_DIR})

signcom_test(NAME test_watchdog SOURCES test_watchdog.cpp LIBS signcom::app)
target_include_directories(test_watchdog PRIVATE ${PROJECT_SOURCE_DIR}/player/app/src)
target_compile_definitions(test_watchdog PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>")
add_dependencies(test_watchdog signcom-dbtool)

# The fault injector: never instrumented (it sits in front of the sanitizer runtime's own
# interceptors; the drivers add verify_asan_link_order=0 to ASAN_OPTIONS for it).
add_library(signcom_fault_io SHARED ${PROJECT_SOURCE_DIR}/tests/fakes/fault_io.cpp)
target_link_libraries(signcom_fault_io PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(signcom_fault_io PRIVATE -U_FORTIFY_SOURCE -fno-sanitize=all)
target_link_options(signcom_fault_io PRIVATE -fno-sanitize=all)
signcom_warnings(signcom_fault_io)

set(_bins $<TARGET_FILE:signcom-dbtool> $<TARGET_FILE:signcom-player> $<TARGET_FILE:signcom_fault_io>)
add_test(NAME reliability_damaged_packs
  COMMAND ${SIGNCOM_PYTHON} ${_here}/damaged_packs.py ${_bins} ${PROJECT_SOURCE_DIR}/tests/data/corpus/corpus.toml
          ${_work}/damaged_packs)
add_test(NAME reliability_pack_faults
  COMMAND ${SIGNCOM_PYTHON} ${_here}/pack_faults.py ${_bins} ${PROJECT_SOURCE_DIR}/tests/data/corpus/corpus.toml
          ${_work}/pack_faults)
# The stall through the real binary needs the headless display (a FIFO --out nobody reads).
if(TARGET signcom::render)
add_test(NAME reliability_watchdog_binary
  COMMAND ${SIGNCOM_PYTHON} ${_here}/watchdog_binary.py ${_bins} ${PROJECT_SOURCE_DIR}/tests/data/corpus/corpus.toml
          ${_work}/watchdog_binary ${PROJECT_SOURCE_DIR}/assets/avatar/signer.glb)
set_tests_properties(reliability_watchdog_binary PROPERTIES ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1")
endif()
