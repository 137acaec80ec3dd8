# signcom::render tests: loading, retargeting and images (no GL), golden images on the headless
# display (llvmpipe), and the glTF animation oracle (pygltflib + numpy).
if(NOT TARGET signcom::render)
  return()
endif()
signcom_test(NAME test_render_load SOURCES test_render_load.cpp
  LIBS signcom::render signcom::gltf signcom::synth draco::draco nlohmann_json::nlohmann_json)
signcom_test(NAME test_render_humanoid SOURCES test_humanoid.cpp test_y4m_join.cpp
  LIBS signcom::render signcom::synth signcom::import nlohmann_json::nlohmann_json)
signcom_test(NAME test_render_gl SOURCES test_render_gl.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::render signcom::gltf signcom::platform signcom::synth)
set_tests_properties(test_render_gl PROPERTIES ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1")

set(SIGNCOM_PYTHON ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python)
add_test(NAME RenderWaveJointsMatchPygltflib
  COMMAND ${SIGNCOM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_oracle.py $<TARGET_FILE:signcom-render-check>
          ${PROJECT_SOURCE_DIR}/tests/data/gltf/RobotExpressive.glb Wave 1.25 0)

# The avatar oracle: meshes, morph deltas, materials and images of the glTF-Transform-compressed
# VALID avatars (EXT_meshopt_compression, KHR_mesh_quantization, EXT_texture_webp) and Godette,
# as load_avatar makes them (render_avatar_dump) and as the Python `meshopt` package, numpy and
# Pillow read them.
add_executable(render_avatar_dump avatar_dump.cpp)
target_link_libraries(render_avatar_dump PRIVATE signcom::render)
signcom_warnings(render_avatar_dump)
add_test(NAME test_render_avatar_oracle
  COMMAND ${SIGNCOM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/avatar_oracle.py $<TARGET_FILE:render_avatar_dump>
          ${PROJECT_SOURCE_DIR}/assets/avatars/VALID_White_F_1_Casual.glb
          ${PROJECT_SOURCE_DIR}/assets/avatars/VALID_Black_M_1_Busi.glb
          ${PROJECT_SOURCE_DIR}/tests/data/gltf/Godette_vrm_v4.vrm
          ${PROJECT_SOURCE_DIR}/tests/data/gltf/MeshoptFilters.glb)
set_tests_properties(test_render_avatar_oracle PROPERTIES TIMEOUT 300)

# The player's rendering sink (signcom::app's RenderSink) on llvmpipe: the eased `set camera`, face
# weights from the frame, the marker patch. Pure parts (camera ease, captures): test_render_parts.
signcom_test(NAME test_render_sink SOURCES test_render_sink.cpp
  LIBS signcom::app signcom::render signcom::platform)
set_tests_properties(test_render_sink PROPERTIES ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1")
signcom_test(NAME test_render_parts SOURCES test_render_parts.cpp LIBS signcom::render)
