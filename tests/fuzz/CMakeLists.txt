# libFuzzer target over the scene loading path (OBJ text -> validated Scene ->
# Embree scene). Seeds: tests/corpus. See docs/accuracy.md, "Robustness".
add_executable(fuzz_load_obj fuzz_load_obj.cpp)
target_link_libraries(fuzz_load_obj PRIVATE pathview_core)
target_link_options(fuzz_load_obj PRIVATE -fsanitize=fuzzer)
target_compile_definitions(fuzz_load_obj PRIVATE PATHVIEW_CORPUS_DIR="${PROJECT_SOURCE_DIR}/tests/corpus")
