cmake_minimum_required(VERSION 3.25)
project(obspace VERSION 0.4.0 LANGUAGES CXX
        DESCRIPTION "Probabilistic obstacle spaces from few samples, for motion planning")

# Settings that belong to the top-level project: a parent project that add_subdirectory()s obspace
# keeps its own build type and output folders.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  # Shared libraries by default: a program that links only obspace::collision then loads no
  # LibTorch, and libobspace_learned.so finds the models installed beside it
  # (<prefix>/share/obspace/models, docs/learning.md). -DBUILD_SHARED_LIBS=OFF builds static ones.
  option(BUILD_SHARED_LIBS "Build obspace's libraries as shared libraries" ON)
endif()

# Which libraries to build (docs/architecture.md). Each one looks up only its own dependencies.
option(OBSPACE_BUILD_LEARNED "Build obspace::learned (the nn generator; LibTorch)" ON)
option(OBSPACE_BUILD_COLLISION "Build obspace::collision (FCL + OMPL collision layer)" ON)
option(OBSPACE_BUILD_SCENARIOS "Build obspace::scenarios (obstacle families; Box2D)" ON)
option(OBSPACE_BUILD_EXPERIMENTS
       "Build obspace::experiments (scenes, flights, runner; needs all of the above)" ON)
option(OBSPACE_BUILD_APPS "Build the obspace command-line apps" ${PROJECT_IS_TOP_LEVEL})
option(OBSPACE_BUILD_TESTS "Build the obspace tests" ${PROJECT_IS_TOP_LEVEL})
option(OBSPACE_BUILD_BENCHMARKS "Build the obspace benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(OBSPACE_WITH_MPI "Let the app run sharded under mpirun or srun when MPI is installed" ON)
# The Python package (python/, docs/python.md): on by default when pybind11-dev and Python's
# headers are present and every library is built.
# Debian's python3 (the one python3-numpy, -pytest and -matplotlib belong to) unless told otherwise,
# not the first python3 on PATH (a pyenv or venv one has no NumPy of Debian's).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 QUIET CONFIG)
if(Python3_FOUND AND pybind11_FOUND AND OBSPACE_BUILD_EXPERIMENTS AND PROJECT_IS_TOP_LEVEL)
  set(obspace_python_default ON)
else()
  set(obspace_python_default OFF)
endif()
option(OBSPACE_BUILD_PYTHON "Build the Python package obspace (pybind11)" ${obspace_python_default})
option(OBSPACE_BUILD_FUZZERS "Build the fuzz targets (tests/fuzz; docs/reliability.md)"
       ${PROJECT_IS_TOP_LEVEL})

if(OBSPACE_BUILD_EXPERIMENTS AND NOT (OBSPACE_BUILD_LEARNED AND OBSPACE_BUILD_COLLISION
                                      AND OBSPACE_BUILD_SCENARIOS))
  message(FATAL_ERROR "obspace: OBSPACE_BUILD_EXPERIMENTS needs the learned, collision and "
                      "scenarios libraries (turn it OFF for a partial build)")
endif()
if(OBSPACE_BUILD_TESTS AND NOT OBSPACE_BUILD_APPS)
  message(FATAL_ERROR "obspace: the tests run the CLI: OBSPACE_BUILD_TESTS needs OBSPACE_BUILD_APPS")
endif()
if((OBSPACE_BUILD_APPS OR OBSPACE_BUILD_TESTS OR OBSPACE_BUILD_BENCHMARKS)
   AND NOT OBSPACE_BUILD_EXPERIMENTS)
  message(FATAL_ERROR "obspace: the apps, tests and benchmarks need every library "
                      "(set OBSPACE_BUILD_APPS, _TESTS and _BENCHMARKS OFF for a partial build)")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/ObspaceDependencies.cmake)
include(cmake/ObspaceLibrary.cmake)

add_library(obspace_warnings INTERFACE)
target_compile_options(obspace_warnings INTERFACE -Wall -Wextra)

set(OBSPACE_COMPONENTS obstacle_space)
obspace_find_core()
add_subdirectory(obstacle_space)
if(OBSPACE_BUILD_LEARNED)
  obspace_find_learned()
  add_subdirectory(obstacle_space/learned)
  list(APPEND OBSPACE_COMPONENTS learned)
endif()
if(OBSPACE_BUILD_COLLISION)
  obspace_find_collision()
  add_subdirectory(planning/collision)
  list(APPEND OBSPACE_COMPONENTS collision)
endif()
if(OBSPACE_BUILD_SCENARIOS)
  obspace_find_scenarios()
  add_subdirectory(scenarios)
  list(APPEND OBSPACE_COMPONENTS scenarios)
endif()
if(OBSPACE_BUILD_EXPERIMENTS)
  obspace_find_experiments()
  add_subdirectory(planning/experiments)
  list(APPEND OBSPACE_COMPONENTS experiments)
endif()

# Seeded distributions shared by the tests and the benchmarks (tests/support).
if(OBSPACE_BUILD_TESTS OR OBSPACE_BUILD_BENCHMARKS)
  add_library(obspace_test_support INTERFACE)
  target_include_directories(obspace_test_support INTERFACE ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(obspace_test_support INTERFACE obspace::obstacle_space)
endif()

if(OBSPACE_BUILD_APPS)
  obspace_find_apps()
  add_subdirectory(apps)
endif()
if(OBSPACE_BUILD_TESTS)
  find_package(GTest QUIET)
  obspace_require(GTest_FOUND libgtest-dev)
  find_package(nlohmann_json 3 QUIET CONFIG)
  obspace_require(nlohmann_json_FOUND nlohmann-json3-dev)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OBSPACE_BUILD_PYTHON)
  obspace_require(pybind11_FOUND pybind11-dev)
  obspace_require(Python3_FOUND python3-dev)
  if(NOT OBSPACE_BUILD_EXPERIMENTS)
    message(FATAL_ERROR "obspace: OBSPACE_BUILD_PYTHON needs every library (OBSPACE_BUILD_EXPERIMENTS)")
  endif()
  add_subdirectory(python)
endif()
if(OBSPACE_BUILD_FUZZERS)
  find_package(nlohmann_json 3 QUIET CONFIG)
  obspace_require(nlohmann_json_FOUND nlohmann-json3-dev)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

# The CMake package: find_package(obspace [COMPONENTS ...]) finds the requested libraries and only
# their dependencies (cmake/obspaceConfig.cmake.in).
configure_package_config_file(cmake/obspaceConfig.cmake.in
  ${PROJECT_BINARY_DIR}/obspaceConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/obspace)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/obspaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/obspaceConfig.cmake ${PROJECT_BINARY_DIR}/obspaceConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/obspace)
