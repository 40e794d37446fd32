add_executable(obspace
  obspace/main.cpp
  obspace/cmd_generate.cpp
  obspace/cmd_compare.cpp
  obspace/cmd_evaluate.cpp
  obspace/cmd_learn.cpp
  obspace/cmd_plan.cpp
  obspace/common.cpp
  obspace/plot.cpp
)
target_link_libraries(obspace PRIVATE obspace::obstacle_space obspace::scenarios obspace::planning CLI11::CLI11
                                      nlohmann_json::nlohmann_json PkgConfig::CAIRO obspace_warnings)

if(OBSPACE_BUILD_BENCHMARKS)
  add_executable(obspace_bench bench/bench_main.cpp bench/bench_planning.cpp)
  target_link_libraries(obspace_bench PRIVATE obspace::obstacle_space obspace::planning benchmark::benchmark
                                              obspace_warnings)
endif()

install(TARGETS obspace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
