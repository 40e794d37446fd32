add_library(obspace_obstacle_space
  src/box_search.cpp
  src/csv.cpp
  src/frame.cpp
  src/generators.cpp
  src/container.cpp
  src/kde.cpp
  src/nn_dataset.cpp
  src/nn_model.cpp
  src/nn_train.cpp
  src/polygon.cpp
  src/registry.cpp
  src/samples.cpp
)
add_library(obspace::obstacle_space ALIAS obspace_obstacle_space)
set_target_properties(obspace_obstacle_space PROPERTIES EXPORT_NAME obstacle_space
                                                        OUTPUT_NAME obspace_obstacle_space)
target_include_directories(obspace_obstacle_space PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(obspace_obstacle_space PUBLIC cxx_std_20)
target_link_libraries(obspace_obstacle_space
  PUBLIC Eigen3::Eigen
  PRIVATE PkgConfig::FFTW3 nlohmann_json::nlohmann_json ${TORCH_LIBRARIES}
          $<BUILD_INTERFACE:obspace_warnings>)
target_compile_definitions(obspace_obstacle_space PRIVATE
  OBSPACE_MODEL_DIR="${PROJECT_SOURCE_DIR}/scenarios/models")

include(GNUInstallDirs)
install(TARGETS obspace_obstacle_space EXPORT obspaceTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
