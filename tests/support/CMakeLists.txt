# Synthetic surveys and networks with known truth, shared by the tests and the benchmarks.
add_library(leverarm_synthetic synthetic_survey.cpp synthetic_network.cpp)
target_include_directories(leverarm_synthetic PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(leverarm_synthetic PUBLIC leverarm::core PRIVATE leverarm_warnings leverarm_sanitizers)
