# libFuzzer target over scene parsing and validation (fuzz/README.md). Configure with the 'fuzz' preset.
add_executable(jetsph_fuzz_scene fuzz_scene.cpp)
target_link_libraries(jetsph_fuzz_scene PRIVATE jetsph_core)
target_link_options(jetsph_fuzz_scene PRIVATE -fsanitize=fuzzer)
