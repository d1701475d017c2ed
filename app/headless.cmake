# Renderer-backed commands (render, movie, figure, accuracy: it draws its chart). Owned by the render work.
target_sources(decm PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/cmd_render.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cmd_export.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cmd_movie.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cmd_figure.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cmd_accuracy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/accuracy/measure.cpp
  ${CMAKE_CURRENT_LIST_DIR}/accuracy/ensemble.cpp
  ${CMAKE_CURRENT_LIST_DIR}/accuracy/chart.cpp
  ${CMAKE_CURRENT_LIST_DIR}/figure_runs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plot.cpp
)
target_link_libraries(decm PRIVATE decm_render PkgConfig::TOMLPP)
