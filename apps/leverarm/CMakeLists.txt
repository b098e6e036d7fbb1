add_executable(leverarm main.cpp cmd_export.cpp cmd_import.cpp cmd_solve.cpp)
target_link_libraries(leverarm PRIVATE leverarm::io leverarm::report CLI11::CLI11 fmt::fmt
                                       leverarm_warnings leverarm_sanitizers)
