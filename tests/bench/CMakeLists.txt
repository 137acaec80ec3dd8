# Google Benchmark programs (make bench). Each budget of docs/architecture.md has one.
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
