# `cmake --install`: the leverarm tool, the libraries with their public headers (include/leverarm,
# and the generated version.hpp), and a CMake package, so that another project does
#   find_package(leverarm REQUIRED)
#   target_link_libraries(app PRIVATE leverarm::leverarm)
# (tests/consumer builds such a project against an installed prefix).
include(CMakePackageConfigHelpers)

if(NOT DEFINED LEVERARM_LAPACK_TARGET)
  set(LEVERARM_LAPACK_TARGET OFF)
endif()
set(LEVERARM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/leverarm)
# The libraries are static: what they link privately (the warning and sanitizer flags, libyaml,
# yaml-cpp) is needed at a consumer's link and goes into the export set with them.
install(TARGETS leverarm_core leverarm_io leverarm_report leverarm_library
                leverarm_warnings leverarm_sanitizers leverarm_yaml leverarm_yaml_cpp
        EXPORT leverarmTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS leverarm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/leverarm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/leverarm/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/leverarm)
install(EXPORT leverarmTargets NAMESPACE leverarm:: DESTINATION ${LEVERARM_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/leverarmConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/leverarmConfig.cmake
                              INSTALL_DESTINATION ${LEVERARM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/leverarmConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/leverarmConfig.cmake ${PROJECT_BINARY_DIR}/leverarmConfigVersion.cmake
        DESTINATION ${LEVERARM_CMAKE_DIR})
