cmake_minimum_required(VERSION 3.25)
project(leverarm VERSION 0.1.0 DESCRIPTION "Lever arms from total-station surveys" LANGUAGES CXX)

option(LEVERARM_WERROR "Treat warnings as errors" OFF)
option(LEVERARM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LEVERARM_BUILD_TESTS "Build the test suite" ON)
option(LEVERARM_BUILD_BENCH "Build the benchmarks (Google Benchmark; the bench preset)" OFF)
option(LEVERARM_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers)" OFF)
# The C and C++ libraries that Debian also ships as static archives (libyaml, yaml-cpp, OpenSSL's
# libcrypto, LAPACKE and OpenBLAS) are linked from them: the dynamic loader's relocations of
# those shared objects are most of the process's start with the shared libraries
# (docs/performance.md, "Start-up and linking"). A missing archive falls back to the shared library.
option(LEVERARM_STATIC_DEPS "Link libyaml, yaml-cpp, libcrypto, LAPACKE and OpenBLAS statically" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)  # the install layout, which the targets' INSTALL_INTERFACE uses
include(cmake/warnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)            # Boost.Math is header-only
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
# leverarm_yaml, leverarm_yaml_cpp: libyaml and yaml-cpp, static when LEVERARM_STATIC_DEPS finds
# their archives.
add_library(leverarm_yaml INTERFACE)
add_library(leverarm_yaml_cpp INTERFACE)
if(LEVERARM_STATIC_DEPS)
  find_library(LEVERARM_YAML_ARCHIVE NAMES libyaml.a)
  find_library(LEVERARM_YAML_CPP_ARCHIVE NAMES libyaml-cpp.a)
endif()
if(LEVERARM_YAML_ARCHIVE)
  target_link_libraries(leverarm_yaml INTERFACE ${LEVERARM_YAML_ARCHIVE})
else()
  target_link_libraries(leverarm_yaml INTERFACE yaml)
endif()
if(LEVERARM_YAML_CPP_ARCHIVE)
  target_link_libraries(leverarm_yaml_cpp INTERFACE ${LEVERARM_YAML_CPP_ARCHIVE})
  target_include_directories(leverarm_yaml_cpp INTERFACE $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
else()
  target_link_libraries(leverarm_yaml_cpp INTERFACE yaml-cpp)
endif()
find_package(RapidJSON REQUIRED)            # the result JSON's streaming writer
find_package(nlohmann_json 3 REQUIRED)       # the tests' independent JSON parser
find_package(CLI11 REQUIRED)
find_package(tinyxml2 REQUIRED)             # LandXML and JobXML imports (keeps line numbers)
if(LEVERARM_STATIC_DEPS)
  set(OPENSSL_USE_STATIC_LIBS TRUE)
endif()
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # the HTML report's SHA-256 of its input

add_subdirectory(src)
add_subdirectory(apps/leverarm)
include(cmake/install.cmake)

if(LEVERARM_BUILD_TESTS OR LEVERARM_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()
if(LEVERARM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LEVERARM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(LEVERARM_FUZZ)
  add_subdirectory(fuzz)
endif()
