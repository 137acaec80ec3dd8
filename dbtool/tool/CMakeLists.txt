# signcom-dbtool: the CLI over the dbtool libraries.
add_executable(signcom-dbtool
  src/main.cpp src/args.cpp src/pack_input.cpp src/pack_decode.cpp
  src/cmd_inspect.cpp src/cmd_pack.cpp src/cmd_info.cpp src/cmd_query.cpp src/cmd_verify.cpp
  src/cmd_export.cpp src/cmd_synth.cpp src/cmd_face_eval.cpp)
target_link_libraries(signcom-dbtool PRIVATE signcom::corpus signcom::packer signcom::pack signcom::index
  signcom::import signcom::synth signcom::facetrain signcom::core nlohmann_json::nlohmann_json)
signcom_warnings(signcom-dbtool)
