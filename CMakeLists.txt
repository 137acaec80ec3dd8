cmake_minimum_required(VERSION 3.25)
project(signcom_player VERSION 0.1.0 LANGUAGES C CXX)

# C++23 with g++ 12: std::expected is available.
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SIGNCOM_WERROR "Treat warnings as errors" OFF)
option(SIGNCOM_BUILD_TESTS "Build unit and integration tests" ON)
option(SIGNCOM_BUILD_BENCH "Build Google Benchmark programs" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SignComTargets)
include(SignComSubdirs)

# Third-party packages, all from Debian 12 (scripts/install-deps.sh installs them).
find_package(glm REQUIRED)
find_package(draco REQUIRED)
find_package(meshoptimizer REQUIRED)  # EXT_meshopt_compression (player/render)
find_package(pugixml REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)  # EXT_texture_webp (player/render)
find_package(PNG REQUIRED)

if(SIGNCOM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(SIGNCOM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Dependencies point one way: dbtool -> player libraries -> platform.
add_subdirectory(platform)
add_subdirectory(player)
add_subdirectory(dbtool)

if(SIGNCOM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SIGNCOM_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES Clang)
  add_subdirectory(tests/fuzz)
endif()
include(SignComInstall)  # install rules and the Debian package (make package, docs/kiosk.md)
