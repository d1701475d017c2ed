# The `decm` executable. Headless commands are always built; the renderer's commands
# come from headless.cmake, the live viewer from viewer.cmake.
add_executable(decm
  main.cpp
  cli.cpp
  progress.cpp
  runner.cpp
  cmd_run.cpp
  cmd_info.cpp
  cmd_bench.cpp
  bench_probe.cpp
  cmd_sweep.cpp
  batch.cpp
  cmd_validate.cpp
  validate/specs.cpp
  validate/measure.cpp
  validate/claims.cpp
  validate/claims_modes.cpp
  validate/claims_wedge.cpp
  validate/claims_structure.cpp
  validate/claims_work.cpp
  validate/report.cpp
  lammps.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
)
# The program's version, commit and build type, regenerated at every build.
add_custom_target(decm_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
  COMMENT "build info")
add_dependencies(decm decm_build_info)
target_include_directories(decm PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(decm PRIVATE decm_engine PkgConfig::TOMLPP CLI11::CLI11 nlohmann_json::nlohmann_json)
include(${CMAKE_CURRENT_SOURCE_DIR}/headless.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/viewer.cmake)
