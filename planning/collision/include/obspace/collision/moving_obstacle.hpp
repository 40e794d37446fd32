#pragma once
/// \file
/// An obstacle space over time (plain data, light to include).

#include <limits>
#include <utility>
#include <vector>

#include <obspace/obstacle_space/space.hpp>

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::collision {

/// One obstacle over time: spaces[k] holds at times[k]; times strictly increasing. A static
/// obstacle has one space (and any one time): it holds at every time. Each space may have several
/// convex parts (matchParts says how parts of consecutive slices are joined into tubes).
struct MovingObstacle {
  std::vector<double> times;          ///< [s]
  std::vector<ObstacleSpace> spaces;  ///< world frame [m]
  /// [s] A moving obstacle that leaves (an aircraft out of the ego's airspace) is absent after
  /// this time: its last slice is at `until`, and no tube, check or cross-section holds it later.
  /// Infinite (the default): present over the whole horizon. Static obstacles never leave.
  double until = std::numeric_limits<double>::infinity();

  /// True if the obstacle is there at time t (t <= until).
  bool presentAt(double t) const { return t <= until; }
};

/// The tubes between two consecutive slices of a multi-part obstacle, as pairs (part of a, part
/// of b): part i of a is joined to the part of b whose centroid is nearest, and part j of b to the
/// part of a whose centroid is nearest (each pair once, in order of i then j). Every part of both
/// slices is in some tube, and a part that splits (one part, then several) or merges is joined to
/// all of them. One part each: the single pair (0, 0).
std::vector<std::pair<std::size_t, std::size_t>> matchParts(const ObstacleSpace& a,
                                                            const ObstacleSpace& b);

}  // namespace obspace::collision
