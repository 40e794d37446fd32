# obspace_add_library(<name> SOURCES ...): the target obspace_<name>, its alias obspace::<name>,
# headers under <dir>/include, installed with its own export set (obspace_<name>Targets), which
# the package config includes when the component <name> is asked for.
function(obspace_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(obspace_${name} ${ARG_SOURCES})
  add_library(obspace::${name} ALIAS obspace_${name})
  set_target_properties(obspace_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME obspace_${name}
                                                   POSITION_INDEPENDENT_CODE ON
                                                   VERSION ${PROJECT_VERSION}
                                                   SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
                                                   INSTALL_RPATH "$ORIGIN")
  target_compile_features(obspace_${name} PUBLIC cxx_std_20)
  target_include_directories(obspace_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(obspace_${name} PRIVATE $<BUILD_INTERFACE:obspace_warnings>)
  install(TARGETS obspace_${name} EXPORT obspace_${name}Targets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# Installs the export set of component <name> (after its targets are complete).
function(obspace_install_export name)
  install(EXPORT obspace_${name}Targets NAMESPACE obspace::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/obspace)
endfunction()
