configure_file(${PROJECT_SOURCE_DIR}/include/leverarm/version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/leverarm/version.hpp @ONLY)

# leverarm::core: the numerics (model, solver, statistics, the whole job). Eigen + Boost.Math + fmt.
add_library(leverarm_core
  core/angle.cpp
  core/error.cpp
  core/frames.cpp
  core/survey.cpp
  model/network.cpp
  model/observation_equations.cpp
  solve/adjustment.cpp
  solve/initial_values.cpp
  stats/quality.cpp
  stats/testing.cpp
  solve_survey.cpp)
add_library(leverarm::core ALIAS leverarm_core)
target_include_directories(leverarm_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_compile_features(leverarm_core PUBLIC cxx_std_20)
target_link_libraries(leverarm_core
  PUBLIC Eigen3::Eigen Boost::headers fmt::fmt
  PRIVATE leverarm_warnings leverarm_sanitizers)

# leverarm::io: the project-file reader, JSON, atomic output files.
add_library(leverarm_io
  io/read_project.cpp
  io/result_json.cpp
  io/write_project.cpp
  io/write_file.cpp)
add_library(leverarm::io ALIAS leverarm_io)
target_link_libraries(leverarm_io
  PUBLIC leverarm::core nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp leverarm_warnings leverarm_sanitizers)

# leverarm::report: human-readable reports.
add_library(leverarm_report report/text_report.cpp)
add_library(leverarm::report ALIAS leverarm_report)
target_link_libraries(leverarm_report
  PUBLIC leverarm::core
  PRIVATE leverarm_warnings leverarm_sanitizers)
