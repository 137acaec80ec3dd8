# signcom::facetrain: face model training (sparse online GP), the pack's face section, and the
# held-out evaluation against the exact GP, RBF interpolation and linear least squares.
find_package(Eigen3 REQUIRED)
signcom_library(NAME facetrain
  SOURCES src/gp.cpp src/face_data.cpp src/face_train.cpp src/face_section_writer.cpp
  PUBLIC_DEPS signcom::face signcom::corpus signcom::core
  PRIVATE_DEPS Eigen3::Eigen)
# Eigen at -O0 is two orders of magnitude slower: the GP code is optimised in every build type so
# that Debug tests and `pack` train in seconds (asserts stay on).
set_source_files_properties(src/gp.cpp src/face_train.cpp PROPERTIES COMPILE_OPTIONS "-O2")
