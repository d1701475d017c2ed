# The DEM engine: no GL, no window, no threads of its own beyond its OpenMP team.
add_library(decm_engine STATIC
  preset.cpp
  preset_schema.cpp
  preset_schema.cpp
  packing.cpp
  neighbour_list.cpp
  pair_kernel.cpp
  wall_forces.cpp
  integrate.cpp
  checks.cpp
  particles.cpp
  contact_table.cpp
  walls.cpp
  run_clock.cpp
  testing.cpp
  parallel/partition.cpp
  world.cpp
  world_build.cpp
  world_frame.cpp
  diagnostics.cpp
  fields.cpp
  faults.cpp
  wedge.cpp
  snapshot.cpp
  stages.cpp
  validation.cpp
)
target_include_directories(decm_engine PUBLIC ${CMAKE_SOURCE_DIR})
# No fused multiply-add anywhere in the engine: the vectorised loops (the pair kernel, the
# element update) must round a vector lane exactly as their scalar remainder does, or the
# result would depend on the thread count (which elements fall into a remainder). The
# portable build has no FMA anyway; this keeps -DDECM_NATIVE=ON deterministic too.
target_compile_options(decm_engine PRIVATE -ffp-contract=off)
target_link_libraries(decm_engine PUBLIC OpenMP::OpenMP_CXX PRIVATE PkgConfig::TOMLPP PkgConfig::XXHASH nlohmann_json::nlohmann_json)
# The pair kernel is compiled for several instruction sets that must give the same bits
# (no fused multiply-add, above); sqrt without errno, and no floating-point traps, so
# that the loop vectorises with selects (engine/pair_kernel.cpp says why).
set_source_files_properties(pair_kernel.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
