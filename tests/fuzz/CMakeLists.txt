# Fuzz targets (docs/reliability.md). Each target is an LLVMFuzzerTestOneInput:
# - with clang and OBSPACE_FUZZ_ENGINE=libfuzzer (the `fuzz` presets) it links libFuzzer and the
#   libraries are built with -fsanitize=fuzzer-no-link,address,undefined (coverage-guided);
# - otherwise (g++, the release and sanitizer test builds) it links driver.cpp, which replays the
#   seed corpus under tests/fuzz/corpus/<target> and seeded random mutations of it; CTest runs
#   that for every target (fuzz_<target>_replay).
# clang 14 cannot compile LibTorch 1.13's headers in C++20, so the libFuzzer build has no
# obspace::learned: its model and dataset targets compile the torch-free file parsers directly,
# and only the g++ build's driver loads whole models and runs nn.
set(OBSPACE_FUZZ_ENGINE "driver" CACHE STRING "libfuzzer (clang) or driver")
set(LEARNED_SRC ${PROJECT_SOURCE_DIR}/obstacle_space/learned/src)
set(EXPERIMENTS_SRC ${PROJECT_SOURCE_DIR}/planning/experiments/src)

function(obspace_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;DEFS" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cpp ${ARG_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  target_include_directories(fuzz_${name} PRIVATE ${LEARNED_SRC} ${LEARNED_SRC}/../include
                                                 ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(fuzz_${name} PRIVATE ${ARG_DEFS})
  if(OBSPACE_FUZZ_ENGINE STREQUAL "libfuzzer")
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${name} PRIVATE driver.cpp)
    # The seed corpus and 300 seeded mutations: seconds; the long runs are by hand.
    add_test(NAME fuzz_${name}_replay
             COMMAND fuzz_${name} -runs=300 -seed=1 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_${name}_replay PROPERTIES TIMEOUT 300 LABELS fuzz)
  endif()
endfunction()

obspace_fuzz_target(csv LIBS obspace::obstacle_space)

if(TARGET obspace_learned)
  obspace_fuzz_target(generators LIBS obspace::learned DEFS OBSPACE_FUZZ_FULL_MODEL)
  obspace_fuzz_target(model LIBS obspace::learned DEFS OBSPACE_FUZZ_FULL_MODEL)
  obspace_fuzz_target(dataset LIBS obspace::learned)
else()
  obspace_fuzz_target(generators LIBS obspace::obstacle_space)
  obspace_fuzz_target(model SOURCES ${LEARNED_SRC}/container.cpp ${LEARNED_SRC}/model_file.cpp
                      LIBS obspace::obstacle_space nlohmann_json::nlohmann_json)
  obspace_fuzz_target(dataset SOURCES ${LEARNED_SRC}/container.cpp ${LEARNED_SRC}/nn_dataset.cpp
                      LIBS obspace::obstacle_space nlohmann_json::nlohmann_json)
endif()

if(TARGET obspace_experiments)
  obspace_fuzz_target(scene LIBS obspace::experiments)
elseif(TARGET obspace_collision AND TARGET obspace_scenarios)
  find_package(yaml-cpp QUIET CONFIG)
  obspace_require(yaml-cpp_FOUND libyaml-cpp-dev)
  # scene.cpp reads a scene's risk key: track certificates (risk.cpp, track_certificate.cpp).
  obspace_fuzz_target(scene SOURCES ${EXPERIMENTS_SRC}/scene.cpp ${EXPERIMENTS_SRC}/planners.cpp
                      ${EXPERIMENTS_SRC}/risk.cpp ${EXPERIMENTS_SRC}/track_certificate.cpp
                      LIBS obspace::collision obspace::scenarios yaml-cpp
                           nlohmann_json::nlohmann_json)
  target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR}/planning/experiments/include)
endif()
