#pragma once
/// \file
/// An obstacle space over time (plain data, light to include).

#include <vector>

#include <obspace/obstacle_space/polygon.hpp>

namespace obspace::planning {

/// One obstacle over time: spaces[k] holds at times[k]; times strictly increasing. A static
/// obstacle has one space (and any one time): it holds at every time.
struct MovingObstacle {
  std::vector<double> times;          ///< [s]
  std::vector<ConvexPolygon> spaces;  ///< world frame [m]
};

}  // namespace obspace::planning
