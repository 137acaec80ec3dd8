# signcom::face: the face model of a pack (parse), marker conditioning, the per-frame GP
# evaluation and the frame's face job (FaceJob::from_pack reads the pack). Pure: no platform or GL
# header.
signcom_library(NAME face
  SOURCES src/face_model.cpp src/marker_conditioner.cpp src/face_kernel.cpp src/face_evaluator.cpp
          src/face_job.cpp
  PUBLIC_DEPS signcom::core
  PRIVATE_DEPS signcom::pack)
# The kernel loop is the per-frame hot path: vectorised at -O3 in every build type (docs/face.md).
set_source_files_properties(src/face_kernel.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
