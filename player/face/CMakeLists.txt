# signcom::face: the face model of a pack (parse), marker conditioning and the per-frame GP
# evaluation. Pure: no platform or GL header.
signcom_library(NAME face
  SOURCES src/face_model.cpp src/marker_conditioner.cpp src/face_kernel.cpp src/face_evaluator.cpp
  PUBLIC_DEPS signcom::core)
# The kernel loop is the per-frame hot path: vectorised at -O3 in every build type (docs/face.md).
set_source_files_properties(src/face_kernel.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
