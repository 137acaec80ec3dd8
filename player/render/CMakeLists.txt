# signcom::render: glTF avatar loading (tinygltf through signcom::gltf, under a private namespace),
# retargeting of corpus poses, the OpenGL ES 3.0 renderer, its overlay passes (marker patch,
# self-view panel), the camera's eased moves and frame outputs (PNG, y4m, contact sheets, captures).
# Built only where EGL/GLES were found (platform/CMakeLists.txt sets SIGNCOM_HAVE_GLES).
if(NOT SIGNCOM_HAVE_GLES)
  return()
endif()
signcom_library(NAME render
  SOURCES src/accessor.cpp src/glb_container.cpp src/draco_primitive.cpp src/meshopt_views.cpp src/image_decode.cpp
          src/material_load.cpp src/avatar_load.cpp src/vrm.cpp src/humanoid.cpp src/face_binding.cpp src/describe.cpp
          src/pose.cpp src/retarget.cpp src/shaders.cpp src/renderer.cpp src/overlay.cpp src/camera_ease.cpp
          src/image_png.cpp src/image_y4m.cpp src/y4m_join.cpp src/capture.cpp
  PUBLIC_DEPS signcom::core glm::glm
  PRIVATE_DEPS signcom::gltf draco::draco meshoptimizer::meshoptimizer PkgConfig::WEBP nlohmann_json::nlohmann_json PNG::PNG
               PkgConfig::GLESV2)

# signcom-render-check: renders a glb at a pose or animation time to PNG (tests and tools).
add_executable(signcom-render-check tools/render_check.cpp)
target_link_libraries(signcom-render-check PRIVATE signcom::render signcom::platform)
signcom_warnings(signcom-render-check)
