# signcom::posesolve: MediaPipe Holistic keypoints (pose-format files) to the corpus skeleton's local
# joint rotations (docs/pose-import.md).
file(GLOB _posesolve_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
signcom_library(NAME posesolve SOURCES ${_posesolve_sources}
  PUBLIC_DEPS signcom::import signcom::core)
