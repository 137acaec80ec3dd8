# Player libraries: pure ones (core, pack, index) include no platform or GL header.
signcom_add_subdirectories(core gltf pack index anim stream plan face render ipc director latency app)
