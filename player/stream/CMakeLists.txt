# Streaming of pack fragments into a bounded pool of decoded fragments (docs/streaming.md).
find_package(Threads REQUIRED)
file(GLOB _stream_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
signcom_library(NAME stream SOURCES ${_stream_sources}
  PUBLIC_DEPS signcom::pack signcom::core glm::glm Threads::Threads)
if(TARGET signcom::anim)
  target_link_libraries(signcom_stream PUBLIC signcom::anim)
else()
  # Stopgap until player/anim has its CMakeLists: the MotionSource interface is header-only.
  target_include_directories(signcom_stream PUBLIC ${PROJECT_SOURCE_DIR}/player/anim/include)
endif()
