signcom_library(NAME core
  SOURCES src/error.cpp src/body_part.cpp src/skeleton.cpp
  PUBLIC_DEPS glm::glm)
