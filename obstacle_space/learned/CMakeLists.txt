# obspace::learned: the transformer generator `nn`, its dataset and model files, training and
# calibration, and where shipped models are found. LibTorch stays in its sources (private).
obspace_add_library(learned SOURCES
  src/container.cpp
  src/model_file.cpp
  src/models.cpp
  src/nn_dataset.cpp
  src/nn_model.cpp
  src/nn_train.cpp
  src/torch_process.cpp
)
target_link_libraries(obspace_learned
  PUBLIC obspace::obstacle_space
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

# The shipped models: copied into the build tree's share/obspace/models (found there by a build
# tree's programs, as in an installed prefix: the folder above build/lib and build/bin) and
# installed to <prefix>/share/obspace/models.
set(OBSPACE_MODEL_SOURCE_DIR ${PROJECT_SOURCE_DIR}/scenarios/models)
set(OBSPACE_BUILD_MODEL_DIR ${PROJECT_BINARY_DIR}/share/obspace/models)
file(GLOB OBSPACE_SHIPPED_MODELS CONFIGURE_DEPENDS ${OBSPACE_MODEL_SOURCE_DIR}/*.obsnn
     ${OBSPACE_MODEL_SOURCE_DIR}/*.json)
set(_copied)
foreach(_model IN LISTS OBSPACE_SHIPPED_MODELS)
  get_filename_component(_name ${_model} NAME)
  add_custom_command(OUTPUT ${OBSPACE_BUILD_MODEL_DIR}/${_name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_model} ${OBSPACE_BUILD_MODEL_DIR}/${_name}
    DEPENDS ${_model} COMMENT "model ${_name}" VERBATIM)
  list(APPEND _copied ${OBSPACE_BUILD_MODEL_DIR}/${_name})
endforeach()
add_custom_target(obspace_models ALL DEPENDS ${_copied})
add_dependencies(obspace_learned obspace_models)
install(FILES ${OBSPACE_SHIPPED_MODELS} DESTINATION ${CMAKE_INSTALL_DATADIR}/obspace/models)

target_compile_definitions(obspace_learned PRIVATE
  OBSPACE_INSTALL_MODEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/obspace/models")
obspace_install_export(learned)
