# Renderer tests (owned by the render work): headless through OSMesa, no display needed.
# Known scenes read back at known pixels, every colour mode on a hand-made stage file,
# PNG size and content, an MP4 whose frame count ffprobe confirms, and the render,
# movie and figure commands run on a hand-made run directory.
add_executable(decm_render_tests
  test_main.cpp
  test_render.cpp
  test_render_commands.cpp
  ${CMAKE_SOURCE_DIR}/app/figure_runs.cpp
  ${CMAKE_SOURCE_DIR}/app/cli.cpp
)
target_include_directories(decm_render_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(decm_render_tests PRIVATE decm_render decm_engine Catch2::Catch2 PkgConfig::TOMLPP stb CLI11::CLI11
                      nlohmann_json::nlohmann_json)
target_compile_definitions(decm_render_tests PRIVATE DECM_EXE="$<TARGET_FILE:decm>")
add_dependencies(decm_render_tests decm)
catch_discover_tests(decm_render_tests TEST_PREFIX "render: ")
