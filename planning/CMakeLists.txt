add_library(obspace_planning
  src/collision.cpp
  src/flight.cpp
  src/runner.cpp
  src/scene.cpp
  src/shapes.cpp
  src/spacetime.cpp
)
add_library(obspace::planning ALIAS obspace_planning)
set_target_properties(obspace_planning PROPERTIES EXPORT_NAME planning OUTPUT_NAME obspace_planning)
target_include_directories(obspace_planning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(obspace_planning
  PUBLIC obspace::obstacle_space obspace::scenarios fcl obspace_ompl
  PRIVATE box2d::box2d yaml-cpp Threads::Threads $<BUILD_INTERFACE:obspace_warnings>)

include(GNUInstallDirs)
install(TARGETS obspace_planning obspace_ompl EXPORT obspaceTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
