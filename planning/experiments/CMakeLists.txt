# obspace::experiments: planning scenes (yaml-cpp), Box2D flights, the scene runner, and training
# sets built from the families with the expert. Everything above it; what the apps use.
obspace_add_library(experiments SOURCES
  src/airspace.cpp
  src/closed_loop.cpp
  src/dataset.cpp
  src/flight.cpp
  src/planners.cpp
  src/problem.cpp
  src/qualify.cpp
  src/reach.cpp
  src/report.cpp
  src/risk.cpp
  src/runner.cpp
  src/scene.cpp
  src/track_certificate.cpp
  src/traffic.cpp
)
target_link_libraries(obspace_experiments
  PUBLIC obspace::collision obspace::scenarios obspace::learned
  PRIVATE box2d::box2d yaml-cpp nlohmann_json::nlohmann_json)

# obspace::planning: the name this library had before the split (0.1), kept for existing users.
add_library(obspace_planning INTERFACE)
add_library(obspace::planning ALIAS obspace_planning)
set_target_properties(obspace_planning PROPERTIES EXPORT_NAME planning)
target_link_libraries(obspace_planning INTERFACE obspace::experiments)
install(TARGETS obspace_planning EXPORT obspace_experimentsTargets)
obspace_install_export(experiments)
