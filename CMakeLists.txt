cmake_minimum_required(VERSION 3.22)
project(decm VERSION 0.1.0 LANGUAGES C CXX)

# The fuzz build (tests/fuzz, docs/FUZZING.md): the engine and the libFuzzer targets only,
# with clang's fuzzer, AddressSanitizer and UndefinedBehaviorSanitizer:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DDECM_FUZZ=ON
option(DECM_FUZZ "Build only the engine and its libFuzzer targets, with clang and the sanitizers" OFF)

# Release by default: the engine is useless at -O0. The fuzz build keeps debug information
# for its reports.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  if(DECM_FUZZ)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  else()
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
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
if(DECM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DECM_FUZZ needs clang's libFuzzer: CC=clang CXX=clang++ cmake -S . -B build-fuzz -DDECM_FUZZ=ON")
  endif()
  # Coverage for libFuzzer in all the code (the targets link the fuzzer itself), and every
  # sanitizer report fatal, so that libFuzzer keeps the input that caused it.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
if(DECM_FUZZ)
  # toml++ from its headers (its header-only mode), so that the parser is instrumented and
  # sanitized with the rest: Debian's libtomlplusplus is built without either, which would
  # leave the fuzzer blind inside the TOML parser.
  find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
  add_library(PkgConfig::TOMLPP INTERFACE IMPORTED)
  set_target_properties(PkgConfig::TOMLPP PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${TOMLPP_INCLUDE_DIR}"
                                                     INTERFACE_COMPILE_DEFINITIONS "TOML_HEADER_ONLY=1")
else()
  pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
endif()
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# The command line (libcli11-dev) and JSON (nlohmann-json3-dev): header-only, from Debian.
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)

# The source tree, so that `decm run table1` finds presets/ from a build tree.
add_compile_definitions(DECM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_subdirectory(engine)
if(DECM_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(render)
add_subdirectory(app)

if(DECM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
