add_executable(leverarm_bench solve_bench.cpp floor_bench.cpp)
target_compile_definitions(leverarm_bench PRIVATE LEVERARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(leverarm_bench PRIVATE leverarm_synthetic leverarm::io benchmark::benchmark leverarm_warnings)
# The solver's private headers (src/solve): the benchmarks time its parts.
target_include_directories(leverarm_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
# make_network S F U k m L [seed] > file.yaml: the synthetic networks of docs/performance.md.
add_executable(make_network make_network.cpp)
target_link_libraries(make_network PRIVATE leverarm_synthetic leverarm::io leverarm_warnings)
