# libFuzzer targets (clang only): `cmake --workflow --preset fuzz` builds them; scripts/fuzz.sh runs
# each for a time with the examples and tests/regress/ as seeds.
add_executable(project_reader_fuzz project_reader_fuzz.cpp)
target_link_libraries(project_reader_fuzz PRIVATE leverarm::io leverarm::report leverarm_sanitizers)
target_link_options(project_reader_fuzz PRIVATE -fsanitize=fuzzer)
add_executable(raw_import_fuzz raw_import_fuzz.cpp)
target_link_libraries(raw_import_fuzz PRIVATE leverarm::io leverarm_sanitizers)
target_link_options(raw_import_fuzz PRIVATE -fsanitize=fuzzer)
