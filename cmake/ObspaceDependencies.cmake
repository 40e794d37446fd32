# Finds obspace's dependencies one library at a time: each obspace_find_<library>() looks up what
# that library links and nothing else, REQUIRED, naming the Debian package when one is missing
# (scripts/deps.sh installs them all). The top-level CMakeLists calls only the finders of the
# libraries it builds, so a collision-only build never looks for LibTorch, Box2D or yaml-cpp.

macro(obspace_require found_var package)
  if(NOT ${found_var})
    message(FATAL_ERROR "obspace: missing dependency '${package}'. Run scripts/deps.sh "
                        "(or: apt-get install -y ${package}).")
  endif()
endmacro()

# obspace::obstacle_space: Eigen, FFTW, threads.
macro(obspace_find_core)
  find_package(Threads REQUIRED)
  find_package(Eigen3 3.3 QUIET NO_MODULE)
  obspace_require(Eigen3_FOUND libeigen3-dev)
  find_package(PkgConfig QUIET)
  obspace_require(PKG_CONFIG_FOUND pkg-config)
  if(NOT TARGET PkgConfig::FFTW3)
    pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET GLOBAL fftw3)
    obspace_require(FFTW3_FOUND libfftw3-dev)
  endif()
endmacro()

# obspace::learned: LibTorch (its BLAS should be OpenBLAS: scripts/deps.sh installs
# libopenblas0-openmp, a run-time choice of Debian's libblas.so.3 alternative, nothing to link),
# nlohmann_json for model and dataset headers.
macro(obspace_find_learned)
  find_package(Torch QUIET CONFIG)
  obspace_require(Torch_FOUND libtorch-dev)
  find_package(nlohmann_json 3 QUIET CONFIG)
  obspace_require(nlohmann_json_FOUND nlohmann-json3-dev)
endmacro()

# obspace::collision: FCL (which brings libccd) and OMPL.
macro(obspace_find_collision)
  find_package(fcl QUIET CONFIG)
  obspace_require(fcl_FOUND libfcl-dev)
  # OMPL 1.5.2 gives variables, no target, and its OMPL_LIBRARIES names Boost libraries by
  # absolute path: wrap libompl alone in our own target, with the Boost headers OMPL's use.
  find_package(ompl QUIET CONFIG)
  obspace_require(OMPL_FOUND libompl-dev)
  find_package(Boost 1.58 QUIET CONFIG)
  obspace_require(Boost_FOUND libboost-dev)
  find_library(OBSPACE_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS})
  obspace_require(OBSPACE_OMPL_LIBRARY libompl-dev)
  if(NOT TARGET obspace_ompl)
    add_library(obspace_ompl INTERFACE)
    set_target_properties(obspace_ompl PROPERTIES EXPORT_NAME ompl)
    target_include_directories(obspace_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
    target_link_libraries(obspace_ompl INTERFACE ${OBSPACE_OMPL_LIBRARY} Boost::headers)
  endif()
endmacro()

# obspace::scenarios: Box2D, nlohmann_json (instance descriptions), threads.
macro(obspace_find_scenarios)
  find_package(box2d QUIET CONFIG)
  obspace_require(box2d_FOUND libbox2d-dev)
  find_package(nlohmann_json 3 QUIET CONFIG)
  obspace_require(nlohmann_json_FOUND nlohmann-json3-dev)
endmacro()

# obspace::experiments: yaml-cpp (scenes) and Box2D (flights), on top of the other four.
macro(obspace_find_experiments)
  find_package(yaml-cpp QUIET CONFIG)
  obspace_require(yaml-cpp_FOUND libyaml-cpp-dev)
endmacro()

# The apps: CLI11, Cairo (pictures), nlohmann_json; benchmarks and tests their own. MPI (the C
# API, FindMPI) is optional: with it the app runs sharded under mpirun or srun (docs/scale.md);
# without it, one process. OBSPACE_WITH_MPI=OFF leaves it out even when it is installed.
macro(obspace_find_apps)
  if(OBSPACE_WITH_MPI)
    set(MPI_CXX_SKIP_MPICXX ON)  # the C API from C++: no deprecated C++ bindings
    find_package(MPI QUIET COMPONENTS CXX)
    if(MPI_CXX_FOUND)
      message(STATUS "obspace: MPI ${MPI_CXX_VERSION} found: the app runs sharded under mpirun")
    else()
      message(STATUS "obspace: MPI not found (libopenmpi-dev): the app runs as one process")
    endif()
  endif()
  find_package(CLI11 QUIET CONFIG)
  obspace_require(CLI11_FOUND libcli11-dev)
  if(NOT TARGET PkgConfig::CAIRO)
    pkg_check_modules(CAIRO QUIET IMPORTED_TARGET cairo)
    obspace_require(CAIRO_FOUND libcairo2-dev)
  endif()
  find_package(nlohmann_json 3 QUIET CONFIG)
  obspace_require(nlohmann_json_FOUND nlohmann-json3-dev)
endmacro()
