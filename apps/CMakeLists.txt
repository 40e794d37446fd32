add_executable(obspace
  obspace/main.cpp
  obspace/cmd_generate.cpp
  obspace/cmd_compare.cpp
  obspace/common.cpp
)
target_link_libraries(obspace PRIVATE obspace::obstacle_space CLI11::CLI11 nlohmann_json::nlohmann_json
                                      obspace_warnings)

if(OBSPACE_BUILD_BENCHMARKS)
  add_executable(obspace_bench bench/bench_main.cpp)
  target_link_libraries(obspace_bench PRIVATE obspace::obstacle_space benchmark::benchmark
                                              obspace_warnings)
endif()

install(TARGETS obspace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
