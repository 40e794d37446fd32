add_library(obspace_scenarios
  src/behavior.cpp
  src/dataset.cpp
  src/evaluation.cpp
  src/family.cpp
  src/gmm.cpp
  src/motion.cpp
  src/sensor.cpp
)
add_library(obspace::scenarios ALIAS obspace_scenarios)
set_target_properties(obspace_scenarios PROPERTIES EXPORT_NAME scenarios OUTPUT_NAME obspace_scenarios)
target_include_directories(obspace_scenarios PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(obspace_scenarios
  PUBLIC obspace::obstacle_space
  PRIVATE box2d::box2d nlohmann_json::nlohmann_json Threads::Threads $<BUILD_INTERFACE:obspace_warnings>)

install(TARGETS obspace_scenarios EXPORT obspaceTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
