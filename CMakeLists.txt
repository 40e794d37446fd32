cmake_minimum_required(VERSION 3.25)
project(obspace VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Probabilistic obstacle spaces from few samples, for motion planning")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(OBSPACE_IS_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
option(OBSPACE_BUILD_APPS "Build the obspace command-line apps" ${OBSPACE_IS_TOP_LEVEL})
option(OBSPACE_BUILD_TESTS "Build the obspace tests" ${OBSPACE_IS_TOP_LEVEL})
option(OBSPACE_BUILD_BENCHMARKS "Build the obspace benchmarks" ${OBSPACE_IS_TOP_LEVEL})

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

add_library(obspace_warnings INTERFACE)
target_compile_options(obspace_warnings INTERFACE -Wall -Wextra)

# Every dependency of the whole stack is looked up now, so a machine that lacks one fails at
# configure time with the name of the Debian package to install (scripts/deps.sh installs all).
include(cmake/ObspaceDependencies.cmake)

find_package(Threads REQUIRED)
add_subdirectory(obstacle_space)
add_subdirectory(scenarios)
add_subdirectory(planning)

if(OBSPACE_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(OBSPACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Installation: headers, libraries and a CMake package (find_package(obspace)).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(EXPORT obspaceTargets NAMESPACE obspace:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/obspace)
configure_package_config_file(cmake/obspaceConfig.cmake.in
  ${PROJECT_BINARY_DIR}/obspaceConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/obspace)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/obspaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/obspaceConfig.cmake ${PROJECT_BINARY_DIR}/obspaceConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/obspace)
