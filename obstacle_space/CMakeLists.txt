# obspace::obstacle_space: samples, polygons, KDE, frames, the classical generators and their
# registry. Eigen (public headers), FFTW (the KDE, private), threads (parallel.hpp). Never LibTorch.
obspace_add_library(obstacle_space SOURCES
  src/box_search.cpp
  src/cluster.cpp
  src/jobs.cpp
  src/csv.cpp
  src/files.cpp
  src/frame.cpp
  src/generators.cpp
  src/kde.cpp
  src/limits.cpp
  src/multi.cpp
  src/options.cpp
  src/oracle.cpp
  src/parallel.cpp
  src/polygon.cpp
  src/registry.cpp
  src/samples.cpp
  src/space.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/revision.cpp
)
# The source revision, read from git at every build (cmake/Revision.cmake rewrites revision.cpp
# only when it changes).
add_custom_target(obspace_revision
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/revision.cpp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/revision.cpp -P ${PROJECT_SOURCE_DIR}/cmake/Revision.cmake
  COMMENT "obspace: reading the source revision"
  VERBATIM)
add_dependencies(obspace_obstacle_space obspace_revision)
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/obspace/obstacle_space/version.hpp
               @ONLY)
target_include_directories(obspace_obstacle_space PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/obspace/obstacle_space/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/obspace/obstacle_space)
target_link_libraries(obspace_obstacle_space
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE PkgConfig::FFTW3)
obspace_install_export(obstacle_space)
