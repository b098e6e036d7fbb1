# A separate project that uses an installed leverarm, as a consumer would: find_package, link
# leverarm::leverarm, solve a project file. tests/consumer/check.sh builds and runs it.
cmake_minimum_required(VERSION 3.25)
project(leverarm_consumer LANGUAGES CXX)
find_package(leverarm 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE leverarm::leverarm)
