# The recognizer socket: protocol (parse/encode), the non-blocking server, systemd activation/notify.
signcom_library(NAME ipc
  SOURCES src/protocol.cpp src/json_reader.cpp src/encode.cpp src/server.cpp src/systemd.cpp
  PUBLIC_DEPS signcom::core
  PRIVATE_DEPS signcom::platform nlohmann_json::nlohmann_json)
