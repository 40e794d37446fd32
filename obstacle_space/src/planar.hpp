#pragma once
// Internal planar helpers shared by polygon.cpp and space.cpp (not installed).

#include <vector>

#include <obspace/obstacle_space/samples.hpp>

namespace obspace::detail {

/// z-component of a x b.
inline double cross(const Point2& a, const Point2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Signed area of the closed vertex loop (positive counter-clockwise), relative to its first
/// vertex so that coordinates far from the origin keep their precision.
inline double shoelace(const std::vector<Point2>& v) {
  if (v.empty())
    return 0.0;
  double twice = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k)
    twice += cross(v[k] - v[0], v[(k + 1) % v.size()] - v[0]);
  return 0.5 * twice;
}

}  // namespace obspace::detail
