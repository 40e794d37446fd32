include(GoogleTest)

add_executable(obspace_tests
  test_samples.cpp
  test_polygon.cpp
  test_kde.cpp
  test_generators.cpp
  test_csv.cpp
  test_scenarios.cpp
  test_nn.cpp
)
target_link_libraries(obspace_tests PRIVATE obspace::obstacle_space obspace::scenarios GTest::gtest_main
                                            nlohmann_json::nlohmann_json obspace_warnings)
target_compile_definitions(obspace_tests PRIVATE OBSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(obspace_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_executable(obspace_planning_tests test_planning.cpp test_spacetime.cpp test_scene.cpp)
target_link_libraries(obspace_planning_tests PRIVATE obspace::planning GTest::gtest_main obspace_warnings)
target_compile_definitions(obspace_planning_tests PRIVATE OBSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(obspace_planning_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# End-to-end tests of the CLI: run the real binary, check exit codes, stdout and stderr.
add_executable(obspace_cli_tests test_cli.cpp)
target_link_libraries(obspace_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json
                                                obspace_warnings)
target_compile_definitions(obspace_cli_tests PRIVATE
  OBSPACE_BIN="$<TARGET_FILE:obspace>"
  OBSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(obspace_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Planner Arena: the OMPL benchmark log goes through /usr/bin/ompl_benchmark_statistics.
add_test(NAME planner_arena_log
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/planner_arena.sh $<TARGET_FILE:obspace>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/scene_small.yaml)
set_tests_properties(planner_arena_log PROPERTIES TIMEOUT 300)

# find_package(obspace) from an installed tree, in a project of its own.
add_test(NAME install_and_consume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_consume.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
