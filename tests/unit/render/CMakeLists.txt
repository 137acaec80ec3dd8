# signcom::render tests: loading, retargeting and images (no GL), golden images on the headless
# display (llvmpipe), and the glTF animation oracle (pygltflib + numpy).
if(NOT TARGET signcom::render)
  return()
endif()
signcom_test(NAME test_render_load SOURCES test_render_load.cpp
  LIBS signcom::render signcom::gltf signcom::synth draco::draco)
signcom_test(NAME test_render_gl SOURCES test_render_gl.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::render signcom::gltf signcom::platform signcom::synth)
set_tests_properties(test_render_gl PROPERTIES ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1")

set(SIGNCOM_PYTHON ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python)
add_test(NAME RenderWaveJointsMatchPygltflib
  COMMAND ${SIGNCOM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_oracle.py $<TARGET_FILE:signcom-render-check>
          ${PROJECT_SOURCE_DIR}/tests/data/gltf/RobotExpressive.glb Wave 1.25 0)
