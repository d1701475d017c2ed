cmake_minimum_required(VERSION 3.22)
project(decm VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the engine is useless at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DECM_NATIVE "Tune for this CPU (-march=native); the default build is portable" OFF)
option(DECM_TSAN "Build with ThreadSanitizer" OFF)
option(DECM_BUILD_VIEWER "Build the live viewer (GLFW + Dear ImGui)" ON)
option(DECM_BUILD_TESTS "Build the Catch2 tests" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-unknown-pragmas)
if(DECM_NATIVE)
  add_compile_options(-march=native)
endif()
if(DECM_TSAN)
  add_compile_options(-fsanitize=thread -g -O1)
  add_link_options(-fsanitize=thread)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# The command line (libcli11-dev) and JSON (nlohmann-json3-dev): header-only, from Debian.
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)

# The source tree, so that `decm run table1` finds presets/ from a build tree.
add_compile_definitions(DECM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_subdirectory(engine)
add_subdirectory(render)
add_subdirectory(app)

if(DECM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
