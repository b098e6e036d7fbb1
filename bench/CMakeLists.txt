add_executable(leverarm_bench solve_bench.cpp ${PROJECT_SOURCE_DIR}/tests/support/synthetic_survey.cpp)
target_include_directories(leverarm_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(leverarm_bench PRIVATE LEVERARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(leverarm_bench PRIVATE leverarm::io benchmark::benchmark leverarm_warnings)
