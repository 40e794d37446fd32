# Finds the whole obspace dependency stack. Each lookup is REQUIRED and names the Debian package,
# so a missing one stops the configure step at once with a clear message.

macro(obspace_require found_var package)
  if(NOT ${found_var})
    message(FATAL_ERROR "obspace: missing dependency '${package}'. Run scripts/deps.sh "
                        "(or: apt-get install -y ${package}).")
  endif()
endmacro()

find_package(Eigen3 3.3 QUIET NO_MODULE)
obspace_require(Eigen3_FOUND libeigen3-dev)

find_package(PkgConfig QUIET)
obspace_require(PKG_CONFIG_FOUND pkg-config)
pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)
obspace_require(FFTW3_FOUND libfftw3-dev)
pkg_check_modules(CAIRO QUIET IMPORTED_TARGET cairo)
obspace_require(CAIRO_FOUND libcairo2-dev)

find_package(CLI11 QUIET CONFIG)
obspace_require(CLI11_FOUND libcli11-dev)
find_package(nlohmann_json 3 QUIET CONFIG)
obspace_require(nlohmann_json_FOUND nlohmann-json3-dev)
find_package(yaml-cpp QUIET CONFIG)
obspace_require(yaml-cpp_FOUND libyaml-cpp-dev)

find_package(ccd QUIET CONFIG)
obspace_require(ccd_FOUND libccd-dev)
find_package(fcl QUIET CONFIG)
obspace_require(fcl_FOUND libfcl-dev)
find_package(box2d QUIET CONFIG)
obspace_require(box2d_FOUND libbox2d-dev)

# OMPL 1.5.2 gives variables, no target, and its OMPL_LIBRARIES names Boost libraries that
# exist only with the matching -dev packages: check them, then wrap libompl in our own target.
find_package(ompl QUIET CONFIG)
obspace_require(OMPL_FOUND libompl-dev)
foreach(_boost_lib serialization filesystem system)
  if(NOT EXISTS /usr/lib/x86_64-linux-gnu/libboost_${_boost_lib}.so AND NOT TARGET Boost::${_boost_lib})
    find_package(Boost QUIET COMPONENTS ${_boost_lib})
    obspace_require(Boost_FOUND libboost-${_boost_lib}-dev)
  endif()
endforeach()
find_library(OBSPACE_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS})
obspace_require(OBSPACE_OMPL_LIBRARY libompl-dev)
if(NOT TARGET obspace_ompl)
  add_library(obspace_ompl INTERFACE)
  set_target_properties(obspace_ompl PROPERTIES EXPORT_NAME ompl)
  target_include_directories(obspace_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(obspace_ompl INTERFACE ${OBSPACE_OMPL_LIBRARY})
endif()

# LibTorch: Debian's libtorch-dev. Its BLAS should be OpenBLAS (libopenblas0-openmp), which is
# about 5x faster than the reference BLAS (see ../shared/DEPENDENCIES.md).
find_package(Torch QUIET CONFIG)
obspace_require(Torch_FOUND libtorch-dev)
find_library(OBSPACE_OPENBLAS NAMES openblas libopenblas.so.0 PATHS /usr/lib/x86_64-linux-gnu/openblas-openmp NO_DEFAULT_PATH)
obspace_require(OBSPACE_OPENBLAS libopenblas0-openmp)

find_package(GTest QUIET)
find_package(benchmark QUIET CONFIG)
if(OBSPACE_BUILD_TESTS)
  obspace_require(GTest_FOUND libgtest-dev)
endif()
if(OBSPACE_BUILD_BENCHMARKS)
  obspace_require(benchmark_FOUND libbenchmark-dev)
endif()
