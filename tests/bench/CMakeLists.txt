# Google Benchmark programs (make bench): one executable per bench_*.cpp, linked with every signcom
# library that exists. Each budget of docs/architecture.md has one.
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
set(_bench_libs)
foreach(_lib core platform pack index anim stream plan face render import posesolve corpus packer synth facetrain ipc)
  if(TARGET signcom::${_lib})
    list(APPEND _bench_libs signcom::${_lib})
  endif()
endforeach()
foreach(_src ${_bench_sources})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  if(_name STREQUAL "bench_anim")
    # The frame path only: it builds without the libraries it does not time (the pose solver makes
    # the pose-imported clip's keys at start-up).
    target_link_libraries(${_name} PRIVATE signcom::anim signcom::synth signcom::import signcom::posesolve
                                           benchmark::benchmark benchmark::benchmark_main)
  else()
    target_link_libraries(${_name} PRIVATE ${_bench_libs} benchmark::benchmark benchmark::benchmark_main)
  endif()
  target_compile_definitions(${_name} PRIVATE SIGNCOM_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
                                              SIGNCOM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  signcom_warnings(${_name})
endforeach()
