# signcom-player: the executable (src/main.cpp) over signcom::app (options, frame loop, session),
# which tests link to run the loop in-process. Renderer and socket server plug in through
# FrameSink and CommandSource (frame_sink.h, docs/player.md).
signcom_library(NAME app
  SOURCES src/options.cpp src/frame_loop.cpp src/player.cpp
  PUBLIC_DEPS signcom::plan signcom::stream signcom::anim signcom::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
add_executable(signcom-player src/main.cpp)
target_link_libraries(signcom-player PRIVATE signcom::app)
signcom_warnings(signcom-player)
