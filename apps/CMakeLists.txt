# The obspace CLI (CLI11, Cairo for pictures, nlohmann_json) and the benchmarks.
add_executable(obspace
  obspace/main.cpp
  obspace/cmd_calibrate.cpp
  obspace/cmd_certify.cpp
  obspace/cmd_certify_track.cpp
  obspace/cmd_compare.cpp
  obspace/cmd_dataset.cpp
  obspace/cmd_evaluate.cpp
  obspace/cmd_example.cpp
  obspace/cmd_generate.cpp
  obspace/cmd_models.cpp
  obspace/cmd_plan.cpp
  obspace/cmd_sample.cpp
  obspace/cmd_scene.cpp
  obspace/cmd_sweep.cpp
  obspace/cmd_qualify.cpp
  obspace/cmd_train.cpp
  obspace/common.cpp
  obspace/html.cpp
  obspace/plot.cpp
  obspace/processes.cpp
  obspace/runtime.cpp
)
if(MPI_CXX_FOUND)
  # Only the app links MPI: the libraries take a Cluster (cluster.hpp) and never start MPI.
  target_link_libraries(obspace PRIVATE MPI::MPI_CXX)
  target_compile_definitions(obspace PRIVATE OBSPACE_HAVE_MPI=1)
endif()
target_link_libraries(obspace PRIVATE obspace::experiments CLI11::CLI11
                                      nlohmann_json::nlohmann_json PkgConfig::CAIRO obspace_warnings)
# The installed app finds its libraries relative to itself, so a relocated prefix still works.
set_target_properties(obspace PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS obspace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(OBSPACE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET CONFIG)
  obspace_require(benchmark_FOUND libbenchmark-dev)
  add_executable(obspace_bench bench/bench_main.cpp bench/bench_planning.cpp
                               bench/bench_flight.cpp)
  target_link_libraries(obspace_bench PRIVATE obspace::learned obspace::collision
                                              obspace::experiments obspace_test_support
                                              benchmark::benchmark obspace_warnings)
endif()
