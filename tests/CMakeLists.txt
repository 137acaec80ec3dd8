# Unit tests mirror the libraries: tests/unit/<library>/.
signcom_add_subdirectories(unit/core unit/codec unit/import unit/posesolve unit/pack unit/index unit/corpus unit/packer
                           unit/synth unit/anim unit/stream unit/face unit/facetrain unit/tool unit/ipc unit/render unit/platform
                           unit/plan unit/director unit/app unit/latency
                           unit/reliability)

# Every public header compiles on its own (a missing include fails the build), as ACL checks.
file(GLOB_RECURSE _public_headers CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/player/*/include/signcom/*.h
  ${PROJECT_SOURCE_DIR}/dbtool/*/include/signcom/*.h
  ${PROJECT_SOURCE_DIR}/platform/include/signcom/*.h)
set(_header_sources)
foreach(_h ${_public_headers})
  file(RELATIVE_PATH _rel ${PROJECT_SOURCE_DIR} ${_h})
  string(MAKE_C_IDENTIFIER ${_rel} _id)
  set(_src ${CMAKE_CURRENT_BINARY_DIR}/header_check/${_id}.cpp)
  if(NOT EXISTS ${_src})
    file(WRITE ${_src} "#include \"${_h}\"\n")
  endif()
  list(APPEND _header_sources ${_src})
endforeach()
add_library(signcom_header_check OBJECT ${_header_sources})
foreach(_lib core platform pack index anim stream plan director app latency face render ipc import posesolve corpus packer synth facetrain)
  if(TARGET signcom::${_lib})
    target_link_libraries(signcom_header_check PRIVATE signcom::${_lib})
  endif()
endforeach()
signcom_warnings(signcom_header_check)

# The evaluation kit on a subset (docs/evaluation.md): two real DSGS signs and one letter rendered by
# signcom-player (headless, llvmpipe), estimated by MediaPipe Holistic (build/evalenv, from
# scripts/eval-env.sh) and checked: each sign retrieved as itself among the 30 real signs, the
# letter recognised by its handshape, the hands detected (--check, signcom_eval/report.py check()).
if(TARGET signcom-player AND TARGET signcom-dbtool)
  add_test(NAME eval_subset
    COMMAND ${PROJECT_SOURCE_DIR}/build/evalenv/bin/python -m signcom_eval --build ${PROJECT_BINARY_DIR}
            --out ${CMAKE_CURRENT_BINARY_DIR}/eval_subset --subset ci --check
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/eval)
  set_tests_properties(eval_subset PROPERTIES TIMEOUT 600 ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1;GLOG_minloglevel=2"
                       PROCESSORS 2)
endif()
# The kit's scores on sequences with known answers (DTW against a brute force, masking, jerk).
add_test(NAME eval_metrics COMMAND ${PROJECT_SOURCE_DIR}/build/evalenv/bin/python test_metrics.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/eval)
