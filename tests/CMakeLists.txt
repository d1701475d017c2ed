find_package(Catch2 2 REQUIRED)
include(Catch)

# Engine tests: physics against analytic answers, presets, determinism, resume.
add_executable(decm_tests
  test_main.cpp
  test_contact_law.cpp
  test_pair_kernel.cpp
  test_integrate.cpp
  test_physics.cpp
  test_fields.cpp
  test_faults.cpp
  test_preset.cpp
  test_readers.cpp
  test_world.cpp
  test_thread_tuner.cpp
  test_validation.cpp
  test_wedge.cpp
  test_stability.cpp
  test_team.cpp
  test_frame_walls.cpp
  test_quasi_static.cpp
  test_corner.cpp
  test_golden.cpp
)
target_include_directories(decm_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(decm_tests PRIVATE decm_engine Catch2::Catch2 PkgConfig::TOMLPP PkgConfig::XXHASH)
catch_discover_tests(decm_tests)

# Command-line tests run the real executable (bad input, exit codes, resume).
include(${CMAKE_CURRENT_LIST_DIR}/cli_tests.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/render_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/viewer_tests.cmake OPTIONAL)
