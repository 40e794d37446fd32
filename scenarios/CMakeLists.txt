# obspace::scenarios: the three obstacle families (motion and sensor simulated in Box2D, behavior
# by EM + GMR) and the paper's evaluation harness.
obspace_add_library(scenarios SOURCES
  src/behavior.cpp
  src/certify.cpp
  src/evaluation.cpp
  src/family.cpp
  src/gmm.cpp
  src/motion.cpp
  src/records.cpp
  src/sensor.cpp
)
target_link_libraries(obspace_scenarios
  PUBLIC obspace::obstacle_space
  PRIVATE box2d::box2d nlohmann_json::nlohmann_json)
obspace_install_export(scenarios)
