include(GoogleTest)

# How a test binary becomes CTest tests. By default each test case is a CTest test of its own
# (gtest_discover_tests): one process per case, so a failure or sanitizer report names its case.
# OBSPACE_TEST_SHARDS=N (the `debug` preset sets it) runs each binary as N CTest tests instead,
# gtest shards (GTEST_TOTAL_SHARDS/GTEST_SHARD_INDEX), each running every Nth case: every process
# of a binary linked with LibTorch spends about 2 s (4-5 s under ASan) loading and registering
# LibTorch's operators before its first test, which was a third of the sanitizer stage's time
# (docs/reliability.md). A failing shard's output names the failing case.
set(OBSPACE_TEST_SHARDS 0 CACHE STRING
    "Run each test binary as this many CTest tests (gtest shards); 0: one CTest test per case")
set(OBSPACE_TEST_TIMEOUT 300 CACHE STRING "Time limit of one CTest test case, seconds")
# LABEL: the binary's label (unit, e2e, mpi); SLOW: its cases that take over 15 s in the release
# build, labelled slow as well (ctest -LE slow leaves them out; docs/reliability.md lists the
# labels). The cases exist only once CTest has run the discovery, so their extra label is set by a
# file CTest includes after the discovered ones (slow_labels.cmake).
set(OBSPACE_SLOW_LABELS ${CMAKE_CURRENT_BINARY_DIR}/slow_labels.cmake)
file(WRITE ${OBSPACE_SLOW_LABELS} "# written by tests/CMakeLists.txt\n")
function(obspace_add_gtest target)
  cmake_parse_arguments(arg "" "LABEL" "SLOW" ${ARGN})
  if(OBSPACE_TEST_SHARDS GREATER 0)
    math(EXPR last "${OBSPACE_TEST_SHARDS} - 1")
    math(EXPR limit "${OBSPACE_TEST_TIMEOUT} * 6")
    foreach(i RANGE ${last})
      set(name ${target}.shard${i}of${OBSPACE_TEST_SHARDS})
      add_test(NAME ${name} COMMAND ${target})
      set_tests_properties(${name} PROPERTIES TIMEOUT ${limit} LABELS ${arg_LABEL} ENVIRONMENT
        "GTEST_TOTAL_SHARDS=${OBSPACE_TEST_SHARDS};GTEST_SHARD_INDEX=${i}")
    endforeach()
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT ${OBSPACE_TEST_TIMEOUT} LABELS ${arg_LABEL})
    foreach(case IN LISTS arg_SLOW)
      file(APPEND ${OBSPACE_SLOW_LABELS}
           "set_tests_properties([=[${case}]=] PROPERTIES LABELS \"${arg_LABEL};slow\")\n")
    endforeach()
  endif()
endfunction()

# One test binary per library, linking that library and what it needs, so the linker enforces
# the layering (docs/architecture.md): a core or collision test process loads no LibTorch.
function(obspace_test_binary target)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBS;SLOW" ${ARGN})
  add_executable(${target} ${arg_SOURCES})
  target_link_libraries(${target} PRIVATE ${arg_LIBS} obspace_test_support GTest::gtest_main
                                          obspace_warnings)
  target_compile_definitions(${target} PRIVATE OBSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  obspace_add_gtest(${target} LABEL unit SLOW ${arg_SLOW})
endfunction()

# obspace::obstacle_space: samples, polygons, KDE, spaces, the worker pool (no LibTorch; also the
# registry's message naming the library that provides nn, core/test_core.cpp).
obspace_test_binary(obspace_core_tests
  SOURCES core/test_core.cpp test_samples.cpp test_polygon.cpp test_kde.cpp test_csv.cpp
          test_parallel.cpp test_space.cpp test_jobs.cpp
  LIBS obspace::obstacle_space)
# obspace::collision: checkers, validators, tubes, neighbours, threads (no LibTorch).
obspace_test_binary(obspace_collision_tests
  SOURCES test_concurrency.cpp test_neighbours.cpp test_tubes.cpp
  LIBS obspace::collision)
# obspace::learned: nn's generator among the others, model files, extremes of every generator.
obspace_test_binary(obspace_learned_tests
  SOURCES test_generators.cpp test_extremes.cpp test_corrupt.cpp
  LIBS obspace::learned nlohmann_json::nlohmann_json)
# test_corrupt.cpp re-seals corrupted files with the container's own checksum (an internal header).
target_include_directories(obspace_learned_tests PRIVATE
                           ${PROJECT_SOURCE_DIR}/obstacle_space/learned/src)
# obspace::scenarios: families, evaluation, certificates, the oracle, the shipped models' quality
# (with obspace::learned for nn).
obspace_test_binary(obspace_scenarios_tests
  SOURCES test_scenarios.cpp test_certify.cpp test_oracle.cpp test_models.cpp
  LIBS obspace::scenarios obspace::learned nlohmann_json::nlohmann_json
  SLOW ShippedModel.FamilyModelsCertifiedOnFewInstancesKeepCorrectnessOnFreshOnes)
# obspace::experiments: scenes, the runner, flights, risk, the closed loop, datasets and training.
obspace_test_binary(obspace_experiments_tests
  SOURCES test_nn.cpp test_planning.cpp test_spacetime.cpp test_scene.cpp test_runner.cpp
          test_fixed_wing.cpp test_workers.cpp test_traffic.cpp
          test_risk.cpp test_closed_loop.cpp test_reach.cpp
  LIBS obspace::experiments
  SLOW Risk.TrackCertificatesHoldOnFreshBehaviorObstacles
       Risk.TrackCertificatesHoldOnFreshMotionAndSensorObstacles)

# End-to-end tests of the CLI: run the real binary, check exit codes, stdout and stderr.
add_executable(obspace_cli_tests test_cli.cpp test_trust.cpp)
target_link_libraries(obspace_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json
                                                obspace_warnings)
target_compile_definitions(obspace_cli_tests PRIVATE
  OBSPACE_BIN="$<TARGET_FILE:obspace>"
  OBSPACE_VERSION="${PROJECT_VERSION}"
  OBSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
obspace_add_gtest(obspace_cli_tests LABEL e2e SLOW Trust.TheCommandLineBehavesAlikeEverywhere)

# The app under mpirun (docs/scale.md): only where the app was built with MPI. Left out of the
# sanitizer stage (OpenMPI's own allocations are reported as leaks there).
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_executable(obspace_mpi_tests test_mpi.cpp)
  target_link_libraries(obspace_mpi_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json
                                                  obspace_warnings)
  target_compile_definitions(obspace_mpi_tests PRIVATE
    OBSPACE_BIN="$<TARGET_FILE:obspace>"
    OBSPACE_MPIEXEC="${MPIEXEC_EXECUTABLE}"
    OBSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  obspace_add_gtest(obspace_mpi_tests LABEL mpi
                    SLOW Mpi.ShardedCommandsWriteTheOutputsOfOneProcessForOneTwoAndThreeRanks
                         Mpi.DataParallelTrainingMatchesOneRankTraining)
endif()

# Planner Arena: the OMPL benchmark log goes through /usr/bin/ompl_benchmark_statistics.
add_test(NAME planner_arena_log
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/planner_arena.sh $<TARGET_FILE:obspace>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/scene_small.yaml)
set_tests_properties(planner_arena_log PROPERTIES TIMEOUT 300 LABELS e2e)

# The plan viewer (obspace plan --html) in headless Chromium through Selenium (Debian's chromium,
# chromium-driver and python3-selenium, installed by scripts/deps.sh; hence Debian's python3, not
# the first on PATH): three times through the slider give different screenshots that show the
# ego, and the play button plays.
add_test(NAME html_viewer_chromium
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser/html_viewer.py
                 $<TARGET_FILE:obspace> ${PROJECT_SOURCE_DIR}/scenarios/scenes/motion_crossing.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/html_viewer)
set_tests_properties(html_viewer_chromium PROPERTIES TIMEOUT 300 LABELS "e2e;browser")

# The installed package, used from projects of their own (tests/install_consume.sh):
# (a) collision only: classical generator + collision layer + an OMPL planner; its link line and
#     ldd output must name no LibTorch, Box2D or yaml-cpp library;
# (b) the full package: nn from the installed models and a scene run, from a relocated copy of the
#     prefix with no source tree in reach.
add_test(NAME install_consume_collision
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_consume.sh collision ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
add_test(NAME install_consume_full
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_consume.sh full ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
# obspace as a subproject: add_subdirectory() from a parent project that sets its own build type
# and output folders, with a collision-only configuration.
add_test(NAME add_subdirectory_parent
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/subproject.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consume_collision install_consume_full add_subdirectory_parent
                     PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE LABELS "install;slow")

# Every recorded result names the shipped models (or ablation variants) that made it and carries
# its provenance, and every table and number of README.md and docs/ equals its JSON
# (scripts/check_recorded.py, scripts/doc_tables.py).
find_program(OBSPACE_PYTHON3 python3)
if(OBSPACE_PYTHON3)
  add_test(NAME recorded_results
           COMMAND ${OBSPACE_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_recorded.py)
  # The libraries read no environment variable and set no process-wide state outside
  # obstacle_space/learned/src/torch_process.cpp (docs/architecture.md, "What the app owns").
  add_test(NAME library_process_state
           COMMAND ${OBSPACE_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_process_state.py)
  # No function in the libraries, the app or the bindings is longer than a screen (60 lines).
  add_test(NAME functions_fit_a_screen
           COMMAND ${OBSPACE_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/long_functions.py --top 5
                   --max 60)
  set_tests_properties(recorded_results library_process_state functions_fit_a_screen
                       PROPERTIES LABELS unit)
endif()

# After every gtest_discover_tests call above, so the discovered cases exist when it runs.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${OBSPACE_SLOW_LABELS})
