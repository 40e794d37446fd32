# obspace::collision: obstacle spaces as FCL convex shapes in a broad phase, OMPL validity
# checkers and motion validators for any OMPL state space, planar and space-time, and the
# STRRTstar planner. FCL, OMPL, Eigen and
# obspace::obstacle_space; no Box2D, yaml-cpp, scenarios or LibTorch.
obspace_add_library(collision SOURCES
  src/box_grid.cpp
  src/collision.cpp
  src/dubins.cpp
  src/shapes.cpp
  src/spacetime.cpp
  src/tubes.cpp
  src/strrtstar.cpp
)
target_link_libraries(obspace_collision PUBLIC obspace::obstacle_space fcl obspace_ompl)
install(TARGETS obspace_ompl EXPORT obspace_collisionTargets)
obspace_install_export(collision)
