# The loaders' fuzzing entry points (entry_points.h): built in every configuration, for the
# regression test over the inputs the fuzzers found (tests/fuzz_regression_test.cpp), and with
# LUCERNA_FUZZ (the `fuzz` preset, clang) one libFuzzer executable per entry point, fuzz_NAME.
add_library(lucerna_fuzz_entry STATIC entry_points.cpp)
target_include_directories(lucerna_fuzz_entry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lucerna_fuzz_entry PUBLIC lucerna_io PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(lucerna_fuzz_entry PRIVATE
  LUCERNA_FUZZ_DATA="${PROJECT_SOURCE_DIR}/tests/data/io")

if(LUCERNA_FUZZ)
  foreach(name toml gltf glb obj image view settings)
    add_executable(fuzz_${name} fuzz_target.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE LUCERNA_FUZZ_ENTRY="${name}")
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${name} PRIVATE lucerna_fuzz_entry)
  endforeach()
endif()
