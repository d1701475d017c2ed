# Viewer tests (owned by the viewer work): the snapshot hand-off between the engine and
find_package(Threads REQUIRED)
# UI threads (run it in a DECM_TSAN build too), and the real viewer under Xvfb.
add_executable(decm_viewer_tests test_viewer_handoff.cpp)
target_include_directories(decm_viewer_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(decm_viewer_tests PRIVATE Catch2::Catch2 Threads::Threads)
catch_discover_tests(decm_viewer_tests TEST_PREFIX "viewer: ")
