# libFuzzer targets over the engine's readers (docs/FUZZING.md): only with DECM_FUZZ, where
# the whole build is instrumented for the fuzzer and compiled with ASan and UBSan.
foreach(t preset set snapshot stages)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_include_directories(fuzz_${t} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(fuzz_${t} PRIVATE decm_engine PkgConfig::TOMLPP PkgConfig::XXHASH)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
