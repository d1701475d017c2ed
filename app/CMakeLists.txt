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
  page_probe.cpp
  cmd_sweep.cpp
  batch.cpp
  cmd_validate.cpp
  lammps.cpp
)
target_include_directories(decm PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(decm PRIVATE decm_engine PkgConfig::TOMLPP)
include(${CMAKE_CURRENT_SOURCE_DIR}/headless.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/viewer.cmake)
