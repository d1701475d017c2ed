# The DEM engine: no GL, no window, no threads of its own beyond OpenMP loops.
add_library(decm_engine STATIC
  preset.cpp
  packing.cpp
  neighbour_list.cpp
  world.cpp
  diagnostics.cpp
  fields.cpp
  faults.cpp
  wedge.cpp
  snapshot.cpp
  stages.cpp
  validation.cpp
)
target_include_directories(decm_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(decm_engine PUBLIC OpenMP::OpenMP_CXX PRIVATE PkgConfig::TOMLPP PkgConfig::XXHASH)
