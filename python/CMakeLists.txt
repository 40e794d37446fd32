# The Python package obspace (docs/python.md): three pybind11 extension modules and the pure-Python
# package around them, laid out in the build tree as ${PROJECT_BINARY_DIR}/python/obspace (so
# PYTHONPATH=build/python imports it) and installed under <prefix>/lib/python3/dist-packages/obspace
# (Debian's convention).
#   _core   spaces, certificates, the planar field, families: obstacle_space, scenarios, collision
#           (no LibTorch, so `import obspace` loads none);
#   _nn     registers nn (obspace::learned, LibTorch): imported on the first nn request;
#   _scene  scenes end to end (obspace::experiments): imported on the first Scene use.
set(OBSPACE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/obspace)
# lib/python3/dist-packages whatever the multiarch library folder (Debian puts Python packages
# there, /usr/lib/x86_64-linux-gnu holds the libraries); the modules find the libraries by a
# relative RPATH, so a relocated prefix works.
set(OBSPACE_PYTHON_INSTALL_DIR lib/python3/dist-packages/obspace)
file(RELATIVE_PATH obspace_python_rpath /p/${OBSPACE_PYTHON_INSTALL_DIR} /p/${CMAKE_INSTALL_LIBDIR})

function(obspace_python_module name source)
  pybind11_add_module(${name} MODULE NO_EXTRAS ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ${ARGN} obspace_warnings)
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${OBSPACE_PYTHON_DIR}
                                           INSTALL_RPATH "$ORIGIN/${obspace_python_rpath}")
  install(TARGETS ${name} LIBRARY DESTINATION ${OBSPACE_PYTHON_INSTALL_DIR})
endfunction()

obspace_python_module(_core src/core.cpp obspace::collision obspace::scenarios)
obspace_python_module(_nn src/nn.cpp obspace::learned obspace::scenarios)
obspace_python_module(_scene src/scene.cpp obspace::experiments)

# The pure-Python part, copied into the build tree on every build (edits show up without a
# reconfigure) and installed beside the modules.
set(OBSPACE_PYTHON_SOURCES __init__.py families.py)
set(copied)
foreach(file ${OBSPACE_PYTHON_SOURCES})
  add_custom_command(OUTPUT ${OBSPACE_PYTHON_DIR}/${file}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/obspace/${file}
                             ${OBSPACE_PYTHON_DIR}/${file}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/obspace/${file} VERBATIM)
  list(APPEND copied ${OBSPACE_PYTHON_DIR}/${file})
  install(FILES obspace/${file} DESTINATION ${OBSPACE_PYTHON_INSTALL_DIR})
endforeach()
add_custom_target(obspace_python ALL DEPENDS ${copied} _core _nn _scene)

if(OBSPACE_BUILD_TESTS)
  # The pytest suite (python/tests) against the build tree's package; the CLI it compares with.
  add_test(NAME python_pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_pytest PROPERTIES
    TIMEOUT 600 LABELS "e2e;python;slow"
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OBSPACE_CLI=$<TARGET_FILE:obspace>;OBSPACE_SOURCE=${PROJECT_SOURCE_DIR}")
endif()
