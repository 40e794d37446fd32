add_library(obspace_planning src/collision.cpp)
add_library(obspace::planning ALIAS obspace_planning)
set_target_properties(obspace_planning PROPERTIES EXPORT_NAME planning OUTPUT_NAME obspace_planning)
target_include_directories(obspace_planning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(obspace_planning
  PUBLIC obspace::obstacle_space fcl $<BUILD_INTERFACE:obspace_ompl>
  PRIVATE $<BUILD_INTERFACE:obspace_warnings>)
