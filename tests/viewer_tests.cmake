# Viewer tests (owned by the viewer work): the snapshot hand-off between the engine and
find_package(Threads REQUIRED)
# UI threads (run it in a DECM_TSAN build too), and the real viewer under Xvfb.
add_executable(decm_viewer_tests test_viewer_handoff.cpp)
target_include_directories(decm_viewer_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(decm_viewer_tests PRIVATE Catch2::Catch2 Threads::Threads)
if(TARGET decm_viewer_core)
  # the engine thread with a real (small) World: pause, single step, inspect, reset, stop
  target_sources(decm_viewer_tests PRIVATE test_viewer_engine.cpp test_viewer_caption.cpp)
  target_link_libraries(decm_viewer_tests PRIVATE decm_viewer_core)
endif()
catch_discover_tests(decm_viewer_tests TEST_PREFIX "viewer: ")

# The real viewer in a window under Xvfb: 200 compression steps, a screenshot of the
# whole window, exit; then the screenshot must show discs and the UI.
find_program(XVFB_RUN xvfb-run)
if(TARGET decm_viewer AND XVFB_RUN)
  add_executable(decm_viewer_screenshot_check test_viewer_screenshot.cpp)
  target_link_libraries(decm_viewer_screenshot_check PRIVATE stb)
  find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb)
  target_include_directories(decm_viewer_screenshot_check PRIVATE ${STB_INCLUDE_DIR})
  set(_shot ${CMAKE_CURRENT_BINARY_DIR}/viewer_xvfb.png)
  add_test(NAME "viewer: window under Xvfb, screenshot shows discs and UI"
           COMMAND sh -c "rm -f '${_shot}' && ${XVFB_RUN} -a -s '-screen 0 1280x800x24' $<TARGET_FILE:decm> view classroom-weak-base --run-steps 200 --screenshot '${_shot}' --quit && $<TARGET_FILE:decm_viewer_screenshot_check> '${_shot}' 1280 800")
  set_tests_properties("viewer: window under Xvfb, screenshot shows discs and UI" PROPERTIES TIMEOUT 600)
  # the README's classroom command: two presets (the second positional was once taken
  # for a second value of the first), at UI scale 1.5
  set(_shot2 ${CMAKE_CURRENT_BINARY_DIR}/viewer_xvfb_two.png)
  add_test(NAME "viewer: the README's two wedges at UI scale 1.5 under Xvfb"
           COMMAND sh -c "rm -f '${_shot2}' && ${XVFB_RUN} -a -s '-screen 0 1280x800x24' $<TARGET_FILE:decm> view classroom-weak-base classroom-strong-base --ui-scale 1.5 --run-steps 200 --screenshot '${_shot2}' --quit && $<TARGET_FILE:decm_viewer_screenshot_check> '${_shot2}' 1280 800")
  set_tests_properties("viewer: the README's two wedges at UI scale 1.5 under Xvfb" PROPERTIES TIMEOUT 600)
endif()
